// The engine is a library free of storage and HTTP: no file under engine/ may include
// SQLite or cpp-httplib, and only the one triangulation file may include CGAL.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {
std::vector<fs::path> engine_files() {
    std::vector<fs::path> files;
    for (auto& e : fs::recursive_directory_iterator(fs::path(ROCKDEM_SOURCE_DIR) / "engine"))
        if (e.is_regular_file()) {
            auto ext = e.path().extension().string();
            if (ext == ".cpp" || ext == ".hpp" || ext == ".h" || ext == ".cc") files.push_back(e.path());
        }
    return files;
}

std::vector<std::string> includes_of(const fs::path& p) {
    std::ifstream in(p);
    std::vector<std::string> out;
    static const std::regex inc(R"(^\s*#\s*include\s*[<"]([^>"]+)[>"])");
    std::string line;
    std::smatch m;
    while (std::getline(in, line))
        if (std::regex_search(line, m, inc)) out.push_back(m[1]);
    return out;
}
}  // namespace

TEST_CASE("engine sources include neither sqlite3.h nor httplib.h", "[engine][boundaries]") {
    auto files = engine_files();
    REQUIRE(files.size() >= 5);  // the scan really found the engine
    for (const auto& f : files)
        for (const auto& inc : includes_of(f)) {
            INFO(f.string() << " includes " << inc);
            CHECK(inc.find("sqlite3.h") == std::string::npos);
            CHECK(inc.find("httplib.h") == std::string::npos);
            CHECK(inc.find("nlohmann/") == std::string::npos);
        }
}

TEST_CASE("CGAL is confined to one engine file", "[engine][boundaries]") {
    std::vector<std::string> with_cgal;
    for (const auto& f : engine_files())
        for (const auto& inc : includes_of(f))
            if (inc.rfind("CGAL/", 0) == 0) {
                with_cgal.push_back(f.string());
                break;
            }
    INFO("files including CGAL: " << with_cgal.size());
    CHECK(with_cgal.size() <= 1);
}
