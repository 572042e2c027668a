# The engine: particles, beams, contacts, time stepping. Links Eigen and CGAL only —
# never SQLite or cpp-httplib (tests/engine/engine_boundaries.cpp enforces it).
file(GLOB_RECURSE ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# The one CGAL file is compiled apart: CGAL's usage requirements add -frounding-math, which on
# every other engine file stops GCC from folding constants such as 1.0/17 (the series in the
# beam kernel and the integrator then cost 16 divisions per beam; measured ~35 % of the step).
set(ENGINE_CGAL_SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/src/sample/triangulation.cpp)
list(REMOVE_ITEM ENGINE_SOURCES ${ENGINE_CGAL_SOURCE})
add_library(rockdem_engine_cgal STATIC ${ENGINE_CGAL_SOURCE})
target_include_directories(rockdem_engine_cgal PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
                                                       ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rockdem_engine_cgal PRIVATE CGAL::CGAL)
add_library(rockdem_engine STATIC ${ENGINE_SOURCES})
target_include_directories(rockdem_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# OpenMP for the deposition force loop and the neighbour search (deterministic per thread count).
find_package(OpenMP REQUIRED)
# xsimd (Debian libxsimd-dev, header-only) for the batched beam kernel; its vector width follows
# the compile target. Its CMake target would add an `xtl` link dependency that only its optional
# xtensor interop needs, so only the headers are used.
find_path(XSIMD_INCLUDE_DIR xsimd/xsimd.hpp REQUIRED)
target_include_directories(rockdem_engine SYSTEM PUBLIC ${XSIMD_INCLUDE_DIR})
target_link_libraries(rockdem_engine PUBLIC Threads::Threads OpenMP::OpenMP_CXX
                      PRIVATE Eigen3::Eigen rockdem_engine_cgal)
# The start-up processor check (src/platform/cpu_check.hpp) is compiled for the x86-64 baseline
# (the last -march wins), so that it runs on any processor and can refuse politely; the anchor
# symbol pulls it out of the archive into every program that links the engine.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/platform/cpu_check.cpp PROPERTIES
                            COMPILE_OPTIONS "-march=x86-64;-mtune=generic")
target_link_options(rockdem_engine INTERFACE "LINKER:--undefined=rockdem_cpu_check_anchor")
# Version, commit and build flags: a generated header only src/version.cpp includes.
target_include_directories(rockdem_engine PRIVATE ${ROCKDEM_GENERATED_DIR})
add_dependencies(rockdem_engine rockdem_build_info)
