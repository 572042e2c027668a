#include "store/store_error.hpp"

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

}  // namespace rockdem::store
