# One Catch2 (v2) executable per layer, mirroring the source tree; every TEST_CASE is
# registered with ctest by catch_discover_tests.
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(rockdem_catch_main OBJECT catch_main.cpp)
target_link_libraries(rockdem_catch_main PUBLIC Catch2::Catch2)

function(rockdem_test_suite name folder)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(${name} ${srcs} $<TARGET_OBJECTS:rockdem_catch_main>)
  target_link_libraries(${name} PRIVATE Catch2::Catch2 ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/engine/src)
  target_compile_definitions(${name} PRIVATE
    ROCKDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    ROCKDEM_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data"
    ROCKDEM_BINARY="$<TARGET_FILE:rockdem>"
    ROCKDEM_TEST_VERSION="${PROJECT_VERSION}")
  add_dependencies(${name} rockdem)
  catch_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                       PROPERTIES TIMEOUT 900)
  set_property(GLOBAL APPEND PROPERTY ROCKDEM_TEST_SUITES "$<TARGET_FILE:${name}>")
endfunction()

rockdem_test_suite(test_engine   engine   rockdem_engine)
rockdem_test_suite(test_config   config   rockdem_config)
rockdem_test_suite(test_store    store    rockdem_store)
rockdem_test_suite(test_analysis analysis rockdem_analysis)
rockdem_test_suite(test_service  service  rockdem_http rockdem_jobs)
rockdem_test_suite(test_cli      cli      rockdem_store rockdem_engine)
rockdem_test_suite(test_export   export   rockdem_export rockdem_engine)

get_property(rockdem_suites GLOBAL PROPERTY ROCKDEM_TEST_SUITES)
list(JOIN rockdem_suites "|" rockdem_suites)
add_test(NAME test_names_are_ctest_safe
  COMMAND ${CMAKE_COMMAND} -DSUITES=${rockdem_suites} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_test_names.cmake)

# The page (web/) under node: its arithmetic (tests/web/units.test.mjs), and its browser test
# (tests/web/browser.test.mjs): headless Chromium, driven by playwright-core from web/node_modules,
# against a real `rockdem serve` with a small finished run. The browser test is registered only
# once the HTTP layer has sources, so the tree tests green before the service lands.
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE)
  add_test(NAME web_units COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/web/units.test.mjs)
endif()
file(GLOB_RECURSE ROCKDEM_HTTP_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/service/http/*.cpp)
if(ROCKDEM_HTTP_SOURCES)
  if(NOT NODE_EXECUTABLE)
    message(FATAL_ERROR "the web_browser test needs node (deploy/setup.sh installs nodejs)")
  endif()
  add_test(NAME web_browser
    COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/web/browser.test.mjs
            --binary $<TARGET_FILE:rockdem> --source ${CMAKE_SOURCE_DIR} --out ${CMAKE_CURRENT_BINARY_DIR}/web)
  set_tests_properties(web_browser PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
endif()
