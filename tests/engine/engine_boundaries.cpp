// The layers hold: every include between two parts of the tree (a room of the engine, a room of
// the service, the benches) is an arrow of the table in ARCHITECTURE.md ("Layers"), which is read
// here so the document and the test cannot drift. The engine is a library free of storage and
// HTTP: no file under engine/ may include SQLite, cpp-httplib or nlohmann, and only the one
// triangulation file may include CGAL.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {
const fs::path kRoot(ROCKDEM_SOURCE_DIR);

std::vector<fs::path> sources_under(const fs::path& dir) {
    std::vector<fs::path> files;
    for (auto& e : fs::recursive_directory_iterator(kRoot / dir))
        if (e.is_regular_file()) {
            auto ext = e.path().extension().string();
            if (ext == ".cpp" || ext == ".hpp" || ext == ".h" || ext == ".cc") files.push_back(e.path());
        }
    std::sort(files.begin(), files.end());
    return files;
}

std::vector<fs::path> engine_files() { return sources_under("engine"); }

struct Include {
    std::string name;
    bool quoted;
};

std::vector<Include> includes_of(const fs::path& p) {
    std::ifstream in(p);
    std::vector<Include> out;
    static const std::regex inc(R"(^\s*#\s*include\s*([<"])([^>"]+)[>"])");
    std::string line;
    std::smatch m;
    while (std::getline(in, line))
        if (line.find("include") != std::string::npos && std::regex_search(line, m, inc)) out.push_back({m[2], m[1] == "\""});
    return out;
}

/// The part a file belongs to: engine/include, engine/<room> (a folder of engine/src; files
/// directly in engine/src are the part engine/src), service/<room>, or bench.
std::string part_of(const fs::path& file) {
    std::vector<std::string> c;
    for (const auto& s : fs::relative(file, kRoot)) c.push_back(s.string());
    if (c.size() >= 2 && c[0] == "engine" && c[1] == "include") return "engine/include";
    if (c.size() >= 4 && c[0] == "engine" && c[1] == "src") return "engine/" + c[2];
    if (c.size() >= 2 && c[0] == "engine") return "engine/src";
    if (c.size() >= 3 && c[0] == "service") return "service/" + c[1];
    return c.empty() ? std::string() : c[0];
}

/// The file a quoted include names, searched as the build searches: beside the including file,
/// then the engine's public headers, its sources, the service folders. None for a generated header.
std::optional<fs::path> resolve(const fs::path& from, const std::string& name) {
    for (const fs::path& dir : {from.parent_path(), kRoot / "engine/include", kRoot / "engine/src", kRoot / "service"})
        if (fs::is_regular_file(dir / name)) return fs::weakly_canonical(dir / name);
    return std::nullopt;
}

/// ARCHITECTURE.md's table `| part | may include |`: part → the parts it may include
/// ("engine/*": any part of the engine, "—": none).
std::map<std::string, std::vector<std::string>> layer_table() {
    std::ifstream in(kRoot / "ARCHITECTURE.md");
    std::map<std::string, std::vector<std::string>> table;
    bool inside = false;
    auto strip = [](std::string s) {
        s.erase(std::remove(s.begin(), s.end(), '`'), s.end());
        const auto b = s.find_first_not_of(' '), e = s.find_last_not_of(' ');
        return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
    };
    for (std::string line; std::getline(in, line);) {
        if (line.rfind("| part | may include |", 0) == 0) {
            inside = true;
            continue;
        }
        if (!inside) continue;
        if (line.rfind("|", 0) != 0) break;
        if (line.rfind("| ---", 0) == 0) continue;
        std::vector<std::string> cells;
        std::stringstream row(line.substr(1));
        for (std::string cell; std::getline(row, cell, '|');) cells.push_back(strip(cell));
        if (cells.size() < 2) continue;
        auto& allowed = table[cells[0]];
        std::stringstream list(cells[1]);
        for (std::string to; std::getline(list, to, ',');)
            if (auto t = strip(to); !t.empty() && t != "—") allowed.push_back(t);
    }
    return table;
}

bool allows(const std::vector<std::string>& allowed, const std::string& to) {
    for (const auto& a : allowed)
        if (a == to || (a.size() > 1 && a.back() == '*' && to.rfind(a.substr(0, a.size() - 1), 0) == 0)) return true;
    return false;
}

std::vector<fs::path> layered_files() {
    std::vector<fs::path> files;
    for (const char* dir : {"engine", "service", "bench"}) {
        auto f = sources_under(dir);
        files.insert(files.end(), f.begin(), f.end());
    }
    return files;
}
}  // namespace

TEST_CASE("ARCHITECTURE.md has a row of the layer table for every part of the tree", "[engine][boundaries][layers]") {
    const auto table = layer_table();
    REQUIRE(table.count("engine/include"));  // the table was found and read
    REQUIRE(table.count("service/cli"));
    std::set<std::string> parts;
    for (const auto& f : layered_files()) parts.insert(part_of(f));
    REQUIRE(parts.size() >= 15);  // the scan really found the rooms
    for (const auto& p : parts) {
        INFO("part " << p << " has no row in ARCHITECTURE.md's layer table");
        CHECK(table.count(p) == 1);
    }
}

TEST_CASE("every include between two parts is an arrow of the layer table", "[engine][boundaries][layers]") {
    const auto table = layer_table();
    REQUIRE(!table.empty());
    std::size_t arrows = 0;
    for (const auto& f : layered_files()) {
        const std::string from = part_of(f);
        const auto row = table.find(from);
        if (row == table.end()) continue;  // reported by the test above
        for (const auto& inc : includes_of(f)) {
            if (!inc.quoted) continue;
            const auto target = resolve(f, inc.name);
            if (!target) continue;
            const std::string to = part_of(*target);
            if (to == from) continue;
            ++arrows;
            INFO(fs::relative(f, kRoot).string() << " (" << from << ") includes " << inc.name << " (" << to
                                                 << "), against the layers of ARCHITECTURE.md");
            CHECK(allows(row->second, to));
        }
    }
    CHECK(arrows > 100);  // the includes were really resolved
}

TEST_CASE("engine sources include neither sqlite3.h nor httplib.h", "[engine][boundaries]") {
    auto files = engine_files();
    REQUIRE(files.size() >= 5);  // the scan really found the engine
    for (const auto& f : files)
        for (const auto& inc : includes_of(f)) {
            INFO(f.string() << " includes " << inc.name);
            CHECK(inc.name.find("sqlite3.h") == std::string::npos);
            CHECK(inc.name.find("httplib.h") == std::string::npos);
            CHECK(inc.name.find("nlohmann/") == std::string::npos);
        }
}

TEST_CASE("CGAL is confined to one engine file", "[engine][boundaries]") {
    std::vector<std::string> with_cgal;
    for (const auto& f : engine_files())
        for (const auto& inc : includes_of(f))
            if (inc.name.rfind("CGAL/", 0) == 0) {
                with_cgal.push_back(f.string());
                break;
            }
    INFO("files including CGAL: " << with_cgal.size());
    CHECK(with_cgal.size() <= 1);
}
