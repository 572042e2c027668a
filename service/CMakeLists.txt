# The service side: configuration, the SQLite store, the projections, the HTTP API and jobs,
# and the `rockdem` command line. Each folder is one library with one set of dependencies.

# A folder with sources becomes a static library; an empty one an interface library, so a
# layer can be laid out before its first source lands.
function(rockdem_service_library name folder)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(srcs)
    add_library(${name} STATIC ${srcs})
    target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${name} PUBLIC ${ARGN})
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${name} INTERFACE ${ARGN})
  endif()
endfunction()

rockdem_service_library(rockdem_config   config   rockdem_engine nlohmann_json::nlohmann_json)
rockdem_service_library(rockdem_store    store    rockdem_engine SQLite::SQLite3 nlohmann_json::nlohmann_json)
# The store carries its migrations: schema/NNN_name.sql are compiled into rockdem_store at
# build time (schema/embed_migrations.cmake), so an installed binary needs no source tree.
file(GLOB ROCKDEM_MIGRATIONS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/schema/*.sql)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/store_migrations.cpp
  COMMAND ${CMAKE_COMMAND} -DSCHEMA_DIR=${CMAKE_SOURCE_DIR}/schema
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/store_migrations.cpp
          -P ${CMAKE_SOURCE_DIR}/schema/embed_migrations.cmake
  DEPENDS ${ROCKDEM_MIGRATIONS} ${CMAKE_SOURCE_DIR}/schema/embed_migrations.cmake
  COMMENT "Embedding schema/*.sql migrations" VERBATIM)
target_sources(rockdem_store PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/store_migrations.cpp)
# The statistics know nothing of storage; the projections of stored runs (bursts cache, the
# stats of stored runs) are the layer above both.
rockdem_service_library(rockdem_analysis analysis rockdem_engine Eigen3::Eigen nlohmann_json::nlohmann_json)
rockdem_service_library(rockdem_projection projection rockdem_analysis rockdem_store)
rockdem_service_library(rockdem_jobs     jobs     rockdem_config rockdem_store rockdem_projection rockdem_export)
rockdem_service_library(rockdem_http     http     rockdem_jobs PkgConfig::HTTPLIB)
rockdem_service_library(rockdem_export   export   rockdem_projection rockdem_config rockdem_store)

file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(rockdem ${CLI_SOURCES})
target_link_libraries(rockdem PRIVATE rockdem_http rockdem_jobs rockdem_config rockdem_store
                                      rockdem_projection rockdem_analysis rockdem_export rockdem_engine)
