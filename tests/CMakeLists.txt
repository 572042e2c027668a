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
    ROCKDEM_TEST_VERSION="${PROJECT_VERSION}"
    ROCKDEM_TEST_NATIVE=$<BOOL:${ROCKDEM_NATIVE}>)
  add_dependencies(${name} rockdem)
  catch_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                       PROPERTIES TIMEOUT 900)
  set_property(GLOBAL APPEND PROPERTY ROCKDEM_TEST_SUITES "$<TARGET_FILE:${name}>")
endfunction()

rockdem_test_suite(test_engine   engine   rockdem_engine)
# The processor check end to end: a program built with the native flags plus an extension the
# build machine may lack (AVX512-FP16), run by tests/engine/platform/cpu_check_test.cpp. It
# carries its own list of build features (cpu_target.cpp compiled with its flags).
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-mavx512fp16 ROCKDEM_CXX_HAS_MAVX512FP16)
if(ROCKDEM_CXX_HAS_MAVX512FP16)
  add_executable(cpu_probe platform/cpu_probe.cpp ${CMAKE_SOURCE_DIR}/engine/src/platform/cpu_target.cpp)
  target_include_directories(cpu_probe PRIVATE ${CMAKE_SOURCE_DIR}/engine/src)
  target_compile_options(cpu_probe PRIVATE -mavx512fp16)
  target_link_libraries(cpu_probe PRIVATE rockdem_engine)
  add_dependencies(test_engine cpu_probe)
  target_compile_definitions(test_engine PRIVATE ROCKDEM_CPU_PROBE="$<TARGET_FILE:cpu_probe>")
endif()
rockdem_test_suite(test_config   config   rockdem_config)
rockdem_test_suite(test_store    store    rockdem_store)
rockdem_test_suite(test_analysis analysis rockdem_analysis)
rockdem_test_suite(test_projection projection rockdem_projection)
rockdem_test_suite(test_service  service  rockdem_http rockdem_jobs)
rockdem_test_suite(test_cli      cli      rockdem_store rockdem_engine)
rockdem_test_suite(test_export   export   rockdem_export rockdem_engine)
# docs/model.md against the code: the configuration table, the commands' options, the routes.
rockdem_test_suite(test_docs     docs     rockdem_jobs rockdem_config)

get_property(rockdem_suites GLOBAL PROPERTY ROCKDEM_TEST_SUITES)
list(JOIN rockdem_suites "|" rockdem_suites)
add_test(NAME test_names_are_ctest_safe
  COMMAND ${CMAKE_COMMAND} -DSUITES=${rockdem_suites} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_test_names.cmake)

# The page (web/) under node: its arithmetic (tests/web/units.test.mjs), and its browser test
# (tests/web/browser.test.mjs): headless Chromium, driven by playwright-core from web/node_modules,
# against a real, installed `rockdem serve` with a small finished run. The browser test is registered only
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
  # The browser test runs against an install into a temporary prefix (tests/install/installed_page.sh).
  add_test(NAME web_browser
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/installed_page.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/web)
  set_tests_properties(web_browser PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  # The page with a script or the plot library missing still lists the runs and shows the failure.
  add_test(NAME web_page_survives_missing_scripts
    COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/web/page_failure.test.mjs
            --binary $<TARGET_FILE:rockdem> --web ${ROCKDEM_WEB_OUT} --source ${CMAKE_SOURCE_DIR})
  set_tests_properties(web_page_survives_missing_scripts PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
  # A TypeScript client generated from the live GET /openapi.json (openapi-typescript,
  # openapi-fetch and tsc from tests/service/openapi_client/node_modules, which deploy/setup.sh
  # installs), type-checked and run against a real `rockdem serve`; the description linted.
  add_test(NAME openapi_generated_client_typechecks_and_runs_a_job_against_serve
    COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/service/openapi_client/client.test.mjs
            --binary $<TARGET_FILE:rockdem> --out ${CMAKE_CURRENT_BINARY_DIR}/openapi_client)
  set_tests_properties(openapi_generated_client_typechecks_and_runs_a_job_against_serve PROPERTIES TIMEOUT 300)
endif()

# The repository alone: no path outside it (tests/repo/self_contained.sh).
add_test(NAME repository_is_self_contained_and_configures_alone
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/repo/self_contained.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(repository_is_self_contained_and_configures_alone PROPERTIES TIMEOUT 300)
# The Debian package built from this tree and inspected (tests/install/deb_package.sh).
find_program(DPKG_DEB_EXECUTABLE dpkg-deb)
if(DPKG_DEB_EXECUTABLE)
  add_test(NAME debian_package_declares_its_dependencies_and_holds_the_page
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/deb_package.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/deb)
  set_tests_properties(debian_package_declares_its_dependencies_and_holds_the_page PROPERTIES TIMEOUT 300)
endif()

# Ensembles on a real single-node Slurm the test starts itself (tests/slurm/): munged,
# slurmctld and slurmd on loopback ports. Skipped (exit 77) without slurm-wlm, munge or root.
add_test(NAME ensemble_slurm_array_requeues_a_terminated_task_and_collects_the_local_pooled_stats
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/ensemble_on_slurm.sh $<TARGET_FILE:rockdem>)
set_tests_properties(ensemble_slurm_array_requeues_a_terminated_task_and_collects_the_local_pooled_stats
  PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
