#pragma once
// The numbered migrations of schema/, compiled into the binary at build time
// (schema/embed_migrations.cmake), and the code that applies them.
#include <vector>

namespace rockdem::store {

class Db;

struct Migration {
    int version;            ///< NNN of schema/NNN_name.sql; PRAGMA user_version after it
    const char* file;       ///< the file name, for error messages
    const char* sql;
};

/// All migrations in version order 1, 2, ..., n (generated source).
const std::vector<Migration>& migrations();

/// Applies every migration newer than the file's user_version, each in its own BEGIN IMMEDIATE
/// transaction that re-reads user_version first (another process may have just migrated).
void apply_migrations(Db& db);

}  // namespace rockdem::store
