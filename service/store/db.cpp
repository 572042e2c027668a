#include "store/db.hpp"

namespace rockdem::store {

Db::Db(std::filesystem::path path, int flags) : path_(std::move(path)) {
    int rc = sqlite3_open_v2(path_.c_str(), &db_, flags | SQLITE_OPEN_NOMUTEX, nullptr);
    if (rc != SQLITE_OK) {
        std::string msg = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
        int code = db_ ? sqlite3_extended_errcode(db_) : rc;
        sqlite3_close(db_);
        db_ = nullptr;
        throw StoreError(path_, "cannot open the store", msg, code);
    }
    sqlite3_extended_result_codes(db_, 1);
}

Db::~Db() {
    // Statements are RAII-finalized before their Db, so close cannot find them open.
    sqlite3_close(db_);
}

void Db::fail(std::string_view context) const {
    throw StoreError(path_, std::string(context), sqlite3_errmsg(db_), sqlite3_extended_errcode(db_));
}

void Db::exec(const std::string& sql, std::string_view context) {
    char* err = nullptr;
    int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err);
    if (rc != SQLITE_OK) {
        std::string msg = err ? err : sqlite3_errstr(rc);
        sqlite3_free(err);
        throw StoreError(path_, std::string(context), msg, sqlite3_extended_errcode(db_));
    }
}

int64_t Db::query_int(const std::string& sql, std::string_view context) {
    Stmt s(*this, sql.c_str());
    try {
        if (!s.step()) throw StoreError(path_, std::string(context), "no row returned");
    } catch (const StoreError& e) {
        throw StoreError(path_, std::string(context), e.sqlite_message(), e.sqlite_code());
    }
    return s.int64(0);
}

std::string Db::query_text(const std::string& sql, std::string_view context) {
    Stmt s(*this, sql.c_str());
    try {
        if (!s.step()) throw StoreError(path_, std::string(context), "no row returned");
    } catch (const StoreError& e) {
        throw StoreError(path_, std::string(context), e.sqlite_message(), e.sqlite_code());
    }
    return s.text(0);
}

Stmt::Stmt(Db& db, const char* sql) : db_(db), sql_(sql) {
    if (sqlite3_prepare_v3(db.handle(), sql, -1, SQLITE_PREPARE_PERSISTENT, &stmt_, nullptr) != SQLITE_OK)
        db.fail(std::string("preparing `") + sql + "`");
}

Stmt::~Stmt() { sqlite3_finalize(stmt_); }

namespace {
void check_bind(Db& db, int rc, int k, const char* sql) {
    if (rc != SQLITE_OK) db.fail("binding parameter " + std::to_string(k) + " of `" + sql + "`");
}
}  // namespace

Stmt& Stmt::bind(int k, int64_t v) {
    check_bind(db_, sqlite3_bind_int64(stmt_, k, v), k, sql_);
    return *this;
}
Stmt& Stmt::bind(int k, double v) {
    check_bind(db_, sqlite3_bind_double(stmt_, k, v), k, sql_);
    return *this;
}
Stmt& Stmt::bind(int k, std::string_view v) {
    check_bind(db_, sqlite3_bind_text(stmt_, k, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT), k,
               sql_);
    return *this;
}
Stmt& Stmt::bind_null(int k) {
    check_bind(db_, sqlite3_bind_null(stmt_, k), k, sql_);
    return *this;
}

bool Stmt::step() {
    int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    // Keep the message before reset() clears it, then leave the statement reusable.
    StoreError e(db_.path(), std::string("executing `") + sql_ + "`", sqlite3_errmsg(db_.handle()),
                 sqlite3_extended_errcode(db_.handle()));
    sqlite3_reset(stmt_);
    throw e;
}

void Stmt::run() {
    while (step()) {
    }
    reset();
}

void Stmt::reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
}

bool Stmt::is_null(int c) const { return sqlite3_column_type(stmt_, c) == SQLITE_NULL; }
int64_t Stmt::int64(int c) const { return sqlite3_column_int64(stmt_, c); }
double Stmt::real(int c) const { return sqlite3_column_double(stmt_, c); }
std::string Stmt::text(int c) const {
    auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, c));
    return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, c))) : std::string();
}
std::optional<int64_t> Stmt::opt_int64(int c) const {
    return is_null(c) ? std::nullopt : std::optional<int64_t>(int64(c));
}
std::optional<double> Stmt::opt_real(int c) const {
    return is_null(c) ? std::nullopt : std::optional<double>(real(c));
}
std::optional<std::string> Stmt::opt_text(int c) const {
    return is_null(c) ? std::nullopt : std::optional<std::string>(text(c));
}

Tx::Tx(Db& db) : db_(db) { db_.exec("BEGIN IMMEDIATE", "starting a write transaction"); }

Tx::~Tx() {
    if (open_) sqlite3_exec(db_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
}

void Tx::commit() {
    db_.exec("COMMIT", "committing a transaction");
    open_ = false;
}

}  // namespace rockdem::store
