#include "store/connection.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "store/migrations.hpp"

namespace rockdem::store {

namespace fs = std::filesystem;

namespace {

/// Clear words for the common ways a path cannot become a store, before SQLite's terse
/// "unable to open database file".
void check_creatable(const fs::path& path) {
    std::error_code ec;
    auto status = fs::status(path, ec);
    if (fs::exists(status)) {
        if (fs::is_directory(status)) throw StoreError(path, "is a directory, not a store file");
        if (access(path.c_str(), R_OK | W_OK) != 0)
            throw StoreError(path, std::string("cannot open the store for writing: ") + std::strerror(errno));
    }
    fs::path dir = path.parent_path().empty() ? fs::path(".") : path.parent_path();
    if (fs::exists(status)) {
        // WAL keeps two files beside the store (-wal, -shm): the directory must take them.
        if (access(dir.c_str(), W_OK | X_OK) != 0)
            throw StoreError(path, "cannot write the store: directory " + dir.string() +
                                       " is not writable (" + std::strerror(errno) +
                                       "), and WAL needs to create the -wal and -shm files there");
        return;
    }
    if (!fs::is_directory(dir, ec))
        throw StoreError(path, "cannot create the store: directory " + dir.string() + " does not exist");
    if (access(dir.c_str(), W_OK | X_OK) != 0)
        throw StoreError(path, "cannot create the store: directory " + dir.string() + " is not writable (" +
                                   std::strerror(errno) + ")");
}

/// Reads the header fields without writing anything. A file that is not SQLite fails here.
int read_version(Db& db) {
    try {
        return static_cast<int>(db.query_int("PRAGMA user_version", "reading the schema version"));
    } catch (const StoreError& e) {
        if ((e.sqlite_code() & 0xff) == SQLITE_NOTADB)
            throw StoreError(db.path(), "is not a rockdem store (not a SQLite database)", e.sqlite_message(),
                             e.sqlite_code());
        throw;
    }
}

/// Refuses SQLite files that belong to something else, and stores newer than this build.
void check_identity(Db& db, int version) {
    int latest = Store::latest_schema_version();
    if (version == 0) {
        auto objects = db.query_int("SELECT count(*) FROM sqlite_schema", "reading the schema");
        if (objects != 0)
            throw StoreError(db.path(), "is a SQLite database but not a rockdem store (schema version 0 with " +
                                            std::to_string(objects) + " objects); refusing to touch it");
        return;
    }
    auto app = db.query_int("PRAGMA application_id", "reading the application id");
    if (app != kApplicationId)
        throw StoreError(db.path(), "is a SQLite database but not a rockdem store (application_id " +
                                        std::to_string(app) + ")");
    if (version > latest)
        throw StoreError(db.path(), "has schema version " + std::to_string(version) +
                                        ", newer than this rockdem understands (" + std::to_string(latest) +
                                        "); use a newer rockdem");
}

void set_busy_timeout(Db& db, const OpenOptions& options) {
    if (sqlite3_busy_timeout(db.handle(), options.busy_timeout_ms) != SQLITE_OK) db.fail("setting busy_timeout");
}

void enable_wal(Db& db) {
    auto mode = db.query_text("PRAGMA journal_mode=WAL", "enabling WAL");
    if (mode != "wal")
        throw StoreError(db.path(), "WAL could not be enabled (journal_mode is '" + mode +
                                        "'); the store needs a local file system");
}

void set_synchronous_normal(Db& db) {
    db.exec("PRAGMA synchronous=NORMAL", "setting synchronous=NORMAL");
    if (db.query_int("PRAGMA synchronous", "verifying synchronous") != 1)
        throw StoreError(db.path(), "synchronous=NORMAL did not take effect");
}

void enable_foreign_keys(Db& db) {
    db.exec("PRAGMA foreign_keys=ON", "enabling foreign keys");
    if (db.query_int("PRAGMA foreign_keys", "verifying foreign keys") != 1)
        throw StoreError(db.path(), "foreign keys could not be enabled");
}

}  // namespace

std::unique_ptr<Db> open_writer_connection(const fs::path& path, const OpenOptions& options) {
    check_creatable(path);
    auto db = std::make_unique<Db>(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    set_busy_timeout(*db, options);
    check_identity(*db, read_version(*db));
    enable_wal(*db);
    set_synchronous_normal(*db);
    enable_foreign_keys(*db);
    apply_migrations(*db);
    return db;
}

std::unique_ptr<Db> open_reader_connection(const fs::path& path, const OpenOptions& options) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw StoreError(path, "no store at this path");
    auto db = std::make_unique<Db>(path, SQLITE_OPEN_READONLY);
    set_busy_timeout(*db, options);
    int version = read_version(*db);
    check_identity(*db, version);
    if (version < Store::latest_schema_version())
        throw StoreError(path, "has schema version " + std::to_string(version) + ", older than this rockdem's " +
                                   std::to_string(Store::latest_schema_version()) +
                                   "; open it read-write once (e.g. `rockdem run`) to migrate it");
    db->exec("PRAGMA query_only=ON", "making the connection query-only");
    return db;
}

}  // namespace rockdem::store
