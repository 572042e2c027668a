# Build-time step (cmake -P): compiles schema/NNN_name.sql into a C++ source so the rockdem
# binary carries its migrations and never reads the source tree at run time.
# Inputs: SCHEMA_DIR (this folder), OUTPUT (the .cpp to write).
file(GLOB files RELATIVE ${SCHEMA_DIR} ${SCHEMA_DIR}/*.sql)
list(SORT files)
set(body "")
set(expected 1)
foreach(name ${files})
  if(NOT name MATCHES "^([0-9][0-9][0-9])_[a-z0-9_]+\\.sql$")
    message(FATAL_ERROR "schema/${name}: migrations are named NNN_name.sql (lower case)")
  endif()
  math(EXPR number "${CMAKE_MATCH_1}")
  if(NOT number EQUAL expected)
    message(FATAL_ERROR "schema/${name}: expected migration number ${expected}; numbers run 1, 2, 3, ... without gaps")
  endif()
  file(READ ${SCHEMA_DIR}/${name} sql)
  string(FIND "${sql}" ")rockdem_sql\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "schema/${name} contains the raw-string delimiter )rockdem_sql\"")
  endif()
  string(APPEND body "        {${number}, \"${name}\", R\"rockdem_sql(${sql})rockdem_sql\"},\n")
  math(EXPR expected "${expected} + 1")
endforeach()
if(expected EQUAL 1)
  message(FATAL_ERROR "no migrations found in ${SCHEMA_DIR}")
endif()
set(text "// Generated from schema/*.sql by schema/embed_migrations.cmake. Do not edit.
#include \"store/migrations.hpp\"

namespace rockdem::store {

const std::vector<Migration>& migrations() {
    static const std::vector<Migration> all = {
${body}    };
    return all;
}

}  // namespace rockdem::store
")
# Only touch the output when it changes, so an unchanged schema does not relink everything.
if(EXISTS ${OUTPUT})
  file(READ ${OUTPUT} old)
  if(old STREQUAL text)
    return()
  endif()
endif()
file(WRITE ${OUTPUT} "${text}")
