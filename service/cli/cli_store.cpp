#include "cli_store.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "command.hpp"

namespace rockdem::cli {

std::string db_path(const Args& args) { return args.get_or("db", "rockdem.sqlite"); }

store::Store open_existing_store(const Args& args) {
    const std::string path = db_path(args);
    if (!std::filesystem::exists(path)) throw UsageError("--db: no store at '" + path + "'");
    return store::Store::open(path);
}

namespace {
int64_t parse_run_id(const std::string& text) {
    errno = 0;
    char* end = nullptr;
    long long v = std::strtoll(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || errno == ERANGE || v < 1)
        throw UsageError("--run: '" + text + "' is not a run id (a positive integer)");
    return v;
}
}  // namespace

int64_t required_run_id(const Args& args) {
    auto v = args.get("run");
    if (!v) throw UsageError("--run ID is required");
    return parse_run_id(*v);
}

std::vector<int64_t> required_run_ids(const Args& args) {
    auto v = args.get("run");
    if (!v) throw UsageError("--run ID[,ID...] is required");
    std::vector<int64_t> ids;
    std::size_t start = 0;
    while (true) {
        std::size_t comma = v->find(',', start);
        ids.push_back(parse_run_id(v->substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return ids;
}

std::optional<double> optional_tc(const Args& args) {
    if (!args.has("tc")) return std::nullopt;
    double tc = args.get_double("tc", 0, 0, 1e300);
    if (!(tc > 0)) throw UsageError("--tc: " + *args.get("tc") + " must be > 0");
    return tc;
}

}  // namespace rockdem::cli
