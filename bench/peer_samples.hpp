// Where the benchmarks find the peer samples (`sample_N.txt` + `bonds_N.txt`): an explicit
// directory (--peer-dir or $ROCKDEM_PEER_SAMPLES) first, else tests/data/, which holds N = 2000
// only (tests/data/README.md). Nothing outside the repository is read unless asked for.
#pragma once
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

namespace rockdem::bench {

/// (particles file, beams file) of peer sample `n`; throws naming the directories searched.
inline std::pair<std::string, std::string> peer_sample_files(const std::string& n, std::string dir = {}) {
    namespace fs = std::filesystem;
    if (dir.empty())
        if (const char* env = std::getenv("ROCKDEM_PEER_SAMPLES"); env && *env) dir = env;
    if (dir.empty()) dir = ROCKDEM_TEST_DATA_DIR;
    const fs::path p = fs::path(dir) / ("sample_" + n + ".txt"), b = fs::path(dir) / ("bonds_" + n + ".txt");
    if (!fs::is_regular_file(p) || !fs::is_regular_file(b))
        throw std::invalid_argument("peer sample " + n + ": no " + p.filename().string() + " and " +
                                    b.filename().string() + " in " + dir +
                                    " (tests/data holds N = 2000; give --peer-dir DIR or $ROCKDEM_PEER_SAMPLES)");
    return {p.string(), b.string()};
}

}  // namespace rockdem::bench
