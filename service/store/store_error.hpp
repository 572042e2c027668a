#pragma once
// Every store failure: what was being done, on which file, and SQLite's own message and code.
#include <filesystem>
#include <stdexcept>
#include <string>

namespace rockdem::store {

class StoreError : public std::runtime_error {
public:
    /// `what()` reads "<path>: <context>: <sqlite message>" (the last part when present).
    StoreError(std::filesystem::path path, const std::string& context,
               std::string sqlite_message = {}, int sqlite_code = 0);

    const std::filesystem::path& path() const { return path_; }
    const std::string& sqlite_message() const { return sqlite_message_; }
    int sqlite_code() const { return sqlite_code_; }  ///< extended result code, 0 = not SQLite's

private:
    std::filesystem::path path_;
    std::string sqlite_message_;
    int sqlite_code_ = 0;
};

}  // namespace rockdem::store
