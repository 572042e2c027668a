# The engine: particles, beams, contacts, time stepping. Links Eigen and CGAL only —
# never SQLite or cpp-httplib (tests/engine/engine_boundaries.cpp enforces it).
file(GLOB_RECURSE ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(rockdem_engine STATIC ${ENGINE_SOURCES})
target_include_directories(rockdem_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# OpenMP for the deposition force loop and the neighbour search (deterministic per thread count).
find_package(OpenMP REQUIRED)
target_link_libraries(rockdem_engine PUBLIC Threads::Threads OpenMP::OpenMP_CXX PRIVATE Eigen3::Eigen CGAL::CGAL)
target_compile_definitions(rockdem_engine PUBLIC
  ROCKDEM_VERSION="${PROJECT_VERSION}" ROCKDEM_GIT_COMMIT="${ROCKDEM_GIT_COMMIT}")
