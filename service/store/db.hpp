#pragma once
// Thin RAII over the SQLite C API, private to the store: a connection (Db), a prepared
// statement (Stmt) and a transaction (Tx). Every failure becomes a StoreError with the file,
// what was being done and SQLite's message.
#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "store/store_error.hpp"

namespace rockdem::store {

class Db {
public:
    /// sqlite3_open_v2 with `flags`; throws StoreError when SQLite refuses the file.
    Db(std::filesystem::path path, int flags);
    ~Db();
    Db(const Db&) = delete;
    Db& operator=(const Db&) = delete;

    sqlite3* handle() const { return db_; }
    const std::filesystem::path& path() const { return path_; }

    /// Runs one or more statements without results.
    void exec(const std::string& sql, std::string_view context);
    /// The integer first column of a one-row statement (PRAGMA user_version, COUNT(*), ...).
    int64_t query_int(const std::string& sql, std::string_view context);
    std::string query_text(const std::string& sql, std::string_view context);

    /// A StoreError for the connection's last failure.
    [[noreturn]] void fail(std::string_view context) const;

private:
    std::filesystem::path path_;
    sqlite3* db_ = nullptr;
};

class Stmt {
public:
    Stmt(Db& db, const char* sql);
    ~Stmt();
    Stmt(const Stmt&) = delete;
    Stmt& operator=(const Stmt&) = delete;

    // Parameters are 1-based as in SQLite; std::nullopt binds NULL.
    Stmt& bind(int k, int64_t v);
    Stmt& bind(int k, int v) { return bind(k, static_cast<int64_t>(v)); }
    Stmt& bind(int k, double v);
    Stmt& bind(int k, std::string_view v);
    Stmt& bind(int k, const char* v) { return bind(k, std::string_view(v)); }
    Stmt& bind(int k, const std::string& v) { return bind(k, std::string_view(v)); }
    Stmt& bind_null(int k);
    template <class T>
    Stmt& bind(int k, const std::optional<T>& v) {
        return v ? bind(k, *v) : bind_null(k);
    }

    /// true while a row is available; false when done. Throws on error.
    bool step();
    /// step() expecting completion (INSERT/UPDATE/DELETE), then reset for reuse.
    void run();
    void reset();
    /// The statement itself, for hot loops that bind and step without the checks above.
    sqlite3_stmt* raw() const { return stmt_; }

    // Columns are 0-based as in SQLite.
    bool is_null(int c) const;
    int64_t int64(int c) const;
    double real(int c) const;
    std::string text(int c) const;
    std::optional<int64_t> opt_int64(int c) const;
    std::optional<double> opt_real(int c) const;
    std::optional<std::string> opt_text(int c) const;

private:
    Db& db_;
    sqlite3_stmt* stmt_ = nullptr;
    const char* sql_;
};

/// BEGIN IMMEDIATE on construction (takes the write lock at once, so busy_timeout applies
/// here and not at a later upgrade that could deadlock); ROLLBACK unless commit() was called.
class Tx {
public:
    explicit Tx(Db& db);
    ~Tx();
    Tx(const Tx&) = delete;
    Tx& operator=(const Tx&) = delete;
    void commit();

private:
    Db& db_;
    bool open_ = true;
};

}  // namespace rockdem::store
