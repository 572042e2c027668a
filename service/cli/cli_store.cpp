#include "cli_store.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "command.hpp"

namespace rockdem::cli {

std::string db_path(const Args& args) {
    std::string path = args.get_or("db", "rockdem.sqlite");
    // A directory is bad input like a missing file, not a failure of the store.
    if (std::filesystem::is_directory(path)) throw UsageError("--db: '" + path + "' is a directory, not a store file");
    return path;
}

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
        const int64_t id = parse_run_id(v->substr(start, comma == std::string::npos ? std::string::npos : comma - start));
        // Pooling a run with itself would count its bursts twice and shrink the errors.
        if (std::find(ids.begin(), ids.end(), id) != ids.end())
            throw UsageError("--run: run " + std::to_string(id) + " is listed twice; an ensemble pools each run once");
        ids.push_back(id);
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return ids;
}

std::optional<double> optional_tc(const Args& args) {
    if (!args.has("tc")) return std::nullopt;
    double tc = args.get_double("tc", 0, -HUGE_VAL, HUGE_VAL);
    if (!(tc > 0)) throw UsageError("--tc: " + *args.get("tc") + " must be a number > 0 (the correlation time)");
    return tc;
}

std::optional<double> optional_length(const Args& args, const std::string& name, const std::string& what) {
    if (!args.has(name)) return std::nullopt;
    double v = args.get_double(name, 0, -HUGE_VAL, HUGE_VAL);
    if (!(v > 0)) throw UsageError("--" + name + ": " + *args.get(name) + " must be a number > 0 (" + what + ")");
    return v;
}

}  // namespace rockdem::cli
