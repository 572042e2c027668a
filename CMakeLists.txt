cmake_minimum_required(VERSION 3.20)
project(rockdem VERSION 0.1.0 LANGUAGES CXX)

# Release with optimisation unless the developer asks for something else.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

option(ROCKDEM_NATIVE "Compile for the build machine's CPU (-march=native); off = a portable binary" OFF)
option(ROCKDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ROCKDEM_BUILD_TESTS "Build the Catch2 test suite" ON)

if(ROCKDEM_NATIVE)
  add_compile_options(-march=native)
endif()
if(ROCKDEM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra)

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
# Debian ships no CMake package for cpp-httplib, only a pkg-config file.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# Provenance baked into the binary: the version, the git commit and the compiler flags, in one
# generated header that only engine/src/version.cpp includes (cmake/build_info.cmake). Each run
# stores them (runs.version, git_commit, build_flags).
string(TOUPPER "${CMAKE_BUILD_TYPE}" ROCKDEM_BUILD_TYPE_UPPER)
get_directory_property(ROCKDEM_COMPILE_OPTIONS COMPILE_OPTIONS)
list(JOIN ROCKDEM_COMPILE_OPTIONS " " ROCKDEM_COMPILE_OPTIONS)
string(STRIP "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_BUILD_TYPE}: ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${ROCKDEM_BUILD_TYPE_UPPER}} ${ROCKDEM_COMPILE_OPTIONS}" ROCKDEM_BUILD_FLAGS)
string(REGEX REPLACE "  +" " " ROCKDEM_BUILD_FLAGS "${ROCKDEM_BUILD_FLAGS}")
set(ROCKDEM_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
add_custom_target(rockdem_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          "-DBUILD_FLAGS=${ROCKDEM_BUILD_FLAGS}" -DOUTPUT=${ROCKDEM_GENERATED_DIR}/rockdem_build_info.h
          -P ${CMAKE_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${ROCKDEM_GENERATED_DIR}/rockdem_build_info.h
  COMMENT "Checking the version, commit and build flags" VERBATIM)

add_subdirectory(engine)
add_subdirectory(service)
add_subdirectory(web)

if(ROCKDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Benchmarks: each bench/*.cpp is one executable `bench_<name>` that prints its figures.
# They are built with the project but never run by ctest.
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
foreach(src ${BENCH_SOURCES})
  get_filename_component(stem ${src} NAME_WE)
  add_executable(bench_${stem} ${src})
  target_include_directories(bench_${stem} PRIVATE ${CMAKE_SOURCE_DIR}/engine/src)
  target_link_libraries(bench_${stem} PRIVATE rockdem_http rockdem_jobs rockdem_config rockdem_store
                                              rockdem_projection rockdem_analysis rockdem_engine)
  target_compile_definitions(bench_${stem} PRIVATE ROCKDEM_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data")
endforeach()

# Installation: the binary, the page, the documentation and the systemd unit under the prefix.
include(GNUInstallDirs)
install(TARGETS rockdem RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${CMAKE_BINARY_DIR}/share/rockdem/web DESTINATION ${CMAKE_INSTALL_DATADIR}/rockdem)
install(FILES README.md ARCHITECTURE.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} FILES_MATCHING PATTERN "*.md")
install(FILES schema/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} RENAME schema.md)
# The manual page rockdem(1) (deploy/rockdem.1.in with the version) and the package's changelog
# and copyright, in the places and form Debian's policy wants: gzip -9n (no name, no time stamp)
# for the page and the changelog.
set(ROCKDEM_PACKAGE_MAINTAINER "rockdem maintainers <maintainers@rockdem.example.org>" CACHE STRING
    "Maintainer of the Debian package (name <address>), also the signer of its changelog")
set(ROCKDEM_VERSION ${PROJECT_VERSION})
set(ROCKDEM_PACKAGE_DIR ${CMAKE_BINARY_DIR}/package)
configure_file(deploy/rockdem.1.in ${ROCKDEM_PACKAGE_DIR}/rockdem.1 @ONLY)
configure_file(deploy/changelog.in ${ROCKDEM_PACKAGE_DIR}/changelog @ONLY)
find_program(GZIP_EXECUTABLE gzip REQUIRED)
foreach(f rockdem.1 changelog)
  add_custom_command(OUTPUT ${ROCKDEM_PACKAGE_DIR}/${f}.gz
    COMMAND ${GZIP_EXECUTABLE} -9nkf ${ROCKDEM_PACKAGE_DIR}/${f}
    DEPENDS ${ROCKDEM_PACKAGE_DIR}/${f} VERBATIM)
endforeach()
add_custom_target(rockdem_package_docs ALL DEPENDS ${ROCKDEM_PACKAGE_DIR}/rockdem.1.gz ${ROCKDEM_PACKAGE_DIR}/changelog.gz)
install(FILES ${ROCKDEM_PACKAGE_DIR}/rockdem.1.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${ROCKDEM_PACKAGE_DIR}/changelog.gz deploy/copyright DESTINATION ${CMAKE_INSTALL_DOCDIR})
# The unit names the installed binary, so it is written at install time for the prefix then in
# force (cmake --install --prefix, or /usr in the Debian package).
install(CODE "
  set(prefix \"\${CMAKE_INSTALL_PREFIX}\")
  file(READ \"${CMAKE_SOURCE_DIR}/deploy/rockdem.service.in\" unit)
  string(REPLACE \"@BINDIR@\" \"\${prefix}/${CMAKE_INSTALL_BINDIR}\" unit \"\${unit}\")
  string(REPLACE \"@DOCDIR@\" \"\${prefix}/${CMAKE_INSTALL_DOCDIR}\" unit \"\${unit}\")
  file(WRITE \"\$ENV{DESTDIR}\${prefix}/lib/systemd/system/rockdem.service\" \"\${unit}\")
  message(STATUS \"Installing: \$ENV{DESTDIR}\${prefix}/lib/systemd/system/rockdem.service\")")

# `cpack -G DEB` in the build tree: a Debian package of the same files. Its dependencies are
# the shared libraries the binary links (computed by dpkg-shlibdeps) plus sqlite3 to query the
# store. Build it from a portable build (no -DROCKDEM_NATIVE=ON) to ship it to other machines.
set(CPACK_PACKAGE_NAME rockdem)
set(CPACK_PACKAGE_VENDOR "rockdem")
set(CPACK_PACKAGE_CONTACT "${ROCKDEM_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${ROCKDEM_PACKAGE_MAINTAINER}")
# Debian ships binaries without their symbol tables (debug symbols belong in a -dbgsym package).
set(CPACK_STRIP_FILES ON)
# Directories 0755 whatever the builder's umask (lintian: non-standard-dir-perm).
set(CPACK_INSTALL_DEFAULT_DIRECTORY_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
# Debian's form: a synopsis under 80 characters, the extended description in lines under 80.
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "bonded-particle DEM of a rock under compression, with burst statistics")
set(CPACK_PACKAGE_DESCRIPTION "rockdem simulates how a porous sedimentary rock breaks under uniaxial
compression (bonded-sphere DEM), turns the cascade of beam breaks into burst
catalogues and statistics, and serves them: SQLite store, HTTP API with job
queue, a web page and the rockdem command line.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "sqlite3")
include(CPack)
