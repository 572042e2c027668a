#pragma once
// Opening a connection with the store's discipline (schema/README.md "Connections"): refuse
// what is not a rockdem store of a known version before touching it; then WAL (verified),
// synchronous=NORMAL (set explicitly: Debian's SQLite defaults to FULL), busy_timeout and
// foreign keys for writers; SQLITE_OPEN_READONLY plus query_only for readers.
#include <filesystem>
#include <memory>

#include "store/db.hpp"
#include "store/store.hpp"

namespace rockdem::store {

/// PRAGMA application_id of a rockdem store: 'ROCK', set by migration 1's transaction.
inline constexpr int kApplicationId = 0x524F434B;

/// A read-write connection to a migrated store (creates and migrates when needed).
std::unique_ptr<Db> open_writer_connection(const std::filesystem::path& path, const OpenOptions& options);
/// A read-only connection to an existing, up-to-date store.
std::unique_ptr<Db> open_reader_connection(const std::filesystem::path& path, const OpenOptions& options);

}  // namespace rockdem::store
