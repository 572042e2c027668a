#include "store/store_error.hpp"
#include "store/store_error_public.hpp"

#include <sqlite3.h>

namespace rockdem::store {

namespace {
std::string compose(const std::filesystem::path& path, const std::string& context, const std::string& sqlite_message) {
    std::string s = path.string() + ": " + context;
    if (!sqlite_message.empty()) s += ": " + sqlite_message;
    return s;
}
}  // namespace

StoreError::StoreError(std::filesystem::path path, const std::string& context, std::string sqlite_message,
                       int sqlite_code)
    : std::runtime_error(compose(path, context, sqlite_message)),
      path_(std::move(path)),
      sqlite_message_(std::move(sqlite_message)),
      sqlite_code_(sqlite_code) {}

bool store_unavailable(const StoreError& e) {
    switch (e.sqlite_code() & 0xff) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
    case SQLITE_NOMEM:
    case SQLITE_READONLY:
    case SQLITE_IOERR:
    case SQLITE_FULL:
    case SQLITE_CANTOPEN:
    case SQLITE_PROTOCOL: return true;
    default: return false;
    }
}

std::string without_path(const StoreError& e) {
    const std::string what = e.what();
    const std::string prefix = e.path().string() + ": ";
    return what.compare(0, prefix.size(), prefix) == 0 ? what.substr(prefix.size()) : what;
}

std::string public_reason(const std::exception& e) {
    const auto* store_error = dynamic_cast<const StoreError*>(&e);
    return store_error ? without_path(*store_error) : e.what();
}

}  // namespace rockdem::store
