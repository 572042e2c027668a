#include "store/connection.hpp"

#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <string>
#include <thread>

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

/// What identifies a file as a rockdem store, read in one statement so that the three values
/// come from one snapshot (another process may be applying migration 1 right now).
struct Header {
    int version = 0;          ///< PRAGMA user_version
    int64_t application_id = 0;
    int64_t objects = 0;      ///< tables, indexes, triggers in sqlite_schema
};

/// Reads the header without writing anything. A file that is not SQLite fails here.
Header read_header(Db& db) {
    try {
        Stmt s(db,
               "SELECT (SELECT user_version FROM pragma_user_version), "
               "(SELECT application_id FROM pragma_application_id), (SELECT count(*) FROM sqlite_schema)");
        if (!s.step()) throw StoreError(db.path(), "reading the store header", "no row returned");
        return {static_cast<int>(s.int64(0)), s.int64(1), s.int64(2)};
    } catch (const StoreError& e) {
        if ((e.sqlite_code() & 0xff) == SQLITE_NOTADB)
            throw StoreError(db.path(), "is not a rockdem store (not a SQLite database)", e.sqlite_message(),
                             e.sqlite_code());
        throw;
    }
}

/// Refuses SQLite files that belong to something else, and stores newer than this build.
void check_identity(Db& db, const Header& h) {
    int latest = Store::latest_schema_version();
    if (h.version == 0) {
        if (h.objects != 0)
            throw StoreError(db.path(), "is a SQLite database but not a rockdem store (schema version 0 with " +
                                            std::to_string(h.objects) + " objects); refusing to touch it");
        return;
    }
    if (h.application_id != kApplicationId)
        throw StoreError(db.path(), "is a SQLite database but not a rockdem store (application_id " +
                                        std::to_string(h.application_id) + ")");
    if (h.version > latest)
        throw StoreError(db.path(), "has schema version " + std::to_string(h.version) +
                                        ", newer than this rockdem understands (" + std::to_string(latest) +
                                        "); use a newer rockdem");
}

void set_busy_timeout(Db& db, const OpenOptions& options) {
    if (sqlite3_busy_timeout(db.handle(), options.busy_timeout_ms) != SQLITE_OK) db.fail("setting busy_timeout");
}

void enable_wal(Db& db, const OpenOptions& options) {
    // Switching the journal mode needs the file to itself, and SQLite reports a concurrent
    // opener's lock as SQLITE_BUSY at once instead of calling the busy handler (deadlock
    // avoidance): retry for as long as the busy timeout would have waited.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(options.busy_timeout_ms);
    std::string mode;
    for (;;) {
        try {
            mode = db.query_text("PRAGMA journal_mode=WAL", "enabling WAL");
            break;
        } catch (const StoreError& e) {
            const int primary = e.sqlite_code() & 0xff;
            if ((primary != SQLITE_BUSY && primary != SQLITE_LOCKED) || std::chrono::steady_clock::now() >= deadline)
                throw;
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
    }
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
    check_identity(*db, read_header(*db));
    enable_wal(*db, options);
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
    auto header = read_header(*db);
    check_identity(*db, header);
    if (header.version < Store::latest_schema_version())
        throw StoreError(path, "has schema version " + std::to_string(header.version) + ", older than this rockdem's " +
                                   std::to_string(Store::latest_schema_version()) +
                                   "; open it read-write once (e.g. `rockdem run`) to migrate it");
    db->exec("PRAGMA query_only=ON", "making the connection query-only");
    return db;
}

}  // namespace rockdem::store
