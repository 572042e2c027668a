// docs/model.md is the reference: these tests compare it with the code, so that it cannot drift.
// §13 against the configuration's one table of ranges and the fields the reader writes, §14
// against every command's options, §15 against the API description, and every "§N" and
// "file.md" reference in the product against the sections and files that exist.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "../cli/shell_command.hpp"
#include "config/run_config.hpp"
#include "jobs/openapi.hpp"
#include "rockdem/config_rules.hpp"

namespace fs = std::filesystem;
using namespace rockdem;

namespace {

const fs::path kSource = ROCKDEM_SOURCE_DIR;

std::string read_text(const fs::path& p) {
    std::ifstream in(p);
    REQUIRE(in);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

/// The text of docs/model.md from the heading "## <number>." to the next "## ".
std::string model_section(int number) {
    const std::string doc = read_text(kSource / "docs" / "model.md");
    const std::string head = "\n## " + std::to_string(number) + ".";
    const auto a = doc.find(head);
    REQUIRE(a != std::string::npos);
    const auto b = doc.find("\n## ", a + head.size());
    return doc.substr(a, b == std::string::npos ? std::string::npos : b - a);
}

std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) out.push_back(line);
    return out;
}

/// The table row of §13 whose first cell names `field` (alone or in a list of fields).
std::string configuration_row(const std::string& section, const std::string& field) {
    for (const std::string& line : lines_of(section)) {
        if (line.rfind("| `", 0) != 0) continue;
        const std::string first = line.substr(0, line.find(" | "));
        if (first.find("`" + field + "`") != std::string::npos) return line;
    }
    return {};
}

/// Every leaf of a JSON object as a dotted path.
void leaves(const nlohmann::json& v, const std::string& path, std::vector<std::string>& out) {
    if (!v.is_object()) {
        out.push_back(path);
        return;
    }
    for (auto it = v.begin(); it != v.end(); ++it) leaves(*it, path.empty() ? it.key() : path + "." + it.key(), out);
}

}  // namespace

TEST_CASE("every range in docs/model.md §13 is the range the configuration is checked with", "[docs]") {
    const std::string section = model_section(13);
    for (const FieldRange& r : field_ranges()) {
        const std::string row = configuration_row(section, r.field);
        INFO(r.field << " " << r.interval());
        REQUIRE_FALSE(row.empty());
        // In JSON "no step trigger" is null, so the step trigger's documented range starts at 1.
        const std::string expected = std::string(r.field) == "checkpoint.every_steps"
                                         ? "[1, " + r.interval().substr(r.interval().find(", ") + 2)
                                         : r.interval();
        INFO(row);
        CHECK(row.find(expected) != std::string::npos);
        if (r.integer) CHECK(row.find("integer") != std::string::npos);
    }
}

TEST_CASE("every field the configuration reader writes has a row in docs/model.md §13", "[docs]") {
    const std::string section = model_section(13);
    RunConfig with_files;
    with_files.sample.file = "p.txt";
    with_files.sample.beams_file = "b.txt";
    std::vector<std::string> fields{"preset"};
    leaves(config::to_json(with_files), "", fields);
    CHECK(fields.size() > 40);
    for (const std::string& f : fields) {
        INFO(f);
        CHECK_FALSE(configuration_row(section, f).empty());
    }
}

TEST_CASE("every option of every command is in docs/model.md §14", "[docs]") {
    const std::string section = model_section(14);
    // Options every command shares are described once, before the table.
    const std::string preamble = section.substr(0, section.find("\n| command |"));
    const auto top = test::run_shell(std::string("'") + ROCKDEM_BINARY + "' --help 2>&1");
    REQUIRE(top.code == 0);
    std::vector<std::string> commands;
    bool in_commands = false;
    for (const std::string& line : lines_of(top.out)) {
        if (line == "commands:") in_commands = true;
        else if (line.empty()) in_commands = false;
        else if (in_commands) commands.push_back(line.substr(2, line.find(' ', 2) - 2));
    }
    REQUIRE(commands.size() >= 9);
    const std::regex option(R"(^  (--[a-z][a-z0-9-]*))");
    for (const std::string& command : commands) {
        // The rows of §14 that document this command.
        std::string rows;
        for (const std::string& line : lines_of(section))
            if (line.rfind("| `rockdem " + command, 0) == 0) rows += line + "\n";
        INFO("rockdem " << command);
        REQUIRE_FALSE(rows.empty());
        const auto help = test::run_shell(std::string("'") + ROCKDEM_BINARY + "' " + command + " --help 2>&1");
        bool in_options = false;
        int options = 0;
        for (const std::string& line : lines_of(help.out)) {
            if (line == "options:") in_options = true;
            std::smatch m;
            if (in_options && std::regex_search(line, m, option)) {
                ++options;
                INFO(m[1]);
                CHECK((rows.find(m[1].str()) != std::string::npos || preamble.find(m[1].str()) != std::string::npos));
            }
        }
        CHECK(options > 0);
    }
}

TEST_CASE("every route of the API description is in docs/model.md §15", "[docs]") {
    const std::string section = model_section(15);
    const auto& paths = jobs::openapi_document().at("paths");
    REQUIRE(paths.size() >= 10);
    for (auto it = paths.begin(); it != paths.end(); ++it) {
        // OpenAPI writes /runs/{id}; the reference writes /runs/<id>.
        const std::string route = std::regex_replace(it.key(), std::regex(R"(\{([a-z_]+)\})"), "<$1>");
        for (auto op = it->begin(); op != it->end(); ++op) {
            std::string method = op.key();
            for (char& c : method) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
            INFO(method << " " << route);
            bool found = false;
            for (const std::string& line : lines_of(section))
                found = found || (line.rfind("| `", 0) == 0 && line.find(method) != std::string::npos &&
                                  line.substr(0, line.find(" | ", 2)).find(route) != std::string::npos);
            CHECK(found);
        }
    }
}

TEST_CASE("every section and document the product refers to exists", "[docs]") {
    const std::string model = read_text(kSource / "docs" / "model.md");
    std::set<std::string> sections;
    const std::regex heading(R"(\n#{2,3} ([0-9]+(\.[0-9]+)?[a-z]?)[. ])");
    for (std::sregex_iterator it(model.begin(), model.end(), heading), end; it != end; ++it) sections.insert((*it)[1]);
    REQUIRE(sections.count("13"));

    const std::regex section_ref(R"(§([0-9]+(\.[0-9]+)?[a-z]?))");
    const std::regex doc_ref(R"((docs/[a-z_]+\.md|ARCHITECTURE\.md|schema/README\.md|deploy/README\.md))");
    const std::regex named_ref(R"re((README|[a-z_]+\.md) "([^"]+)")re");
    std::vector<std::string> dead;
    const std::set<std::string> extensions = {".cpp", ".hpp", ".md", ".js", ".mjs", ".sh", ".html", ".sql", ".txt", ".in"};
    for (const char* top : {"engine", "service", "bench", "web", "docs", "schema", "deploy", "tests"}) {
        for (auto it = fs::recursive_directory_iterator(kSource / top); it != fs::recursive_directory_iterator(); ++it) {
            if (it->is_directory() && (it->path().filename() == "node_modules" || it->path().filename() == "data")) {
                it.disable_recursion_pending();
                continue;
            }
            if (!it->is_regular_file() || !extensions.count(it->path().extension().string())) continue;
            const std::string rel = fs::relative(it->path(), kSource).string();
            int line_no = 0;
            for (const std::string& line : lines_of(read_text(it->path()))) {
                ++line_no;
                // Other documents' sections (an RFC, a textbook) are theirs.
                if (line.find("RFC") != std::string::npos || line.find("Recipes") != std::string::npos) continue;
                for (std::sregex_iterator m(line.begin(), line.end(), section_ref), end; m != end; ++m)
                    if (!sections.count((*m)[1])) dead.push_back(rel + ":" + std::to_string(line_no) + ": " + (*m)[0].str());
                for (std::sregex_iterator m(line.begin(), line.end(), doc_ref), end; m != end; ++m)
                    if (!fs::exists(kSource / (*m)[1].str())) dead.push_back(rel + ":" + std::to_string(line_no) + ": " + (*m)[0].str());
                for (std::sregex_iterator m(line.begin(), line.end(), named_ref), end; m != end; ++m)
                    dead.push_back(rel + ":" + std::to_string(line_no) + ": " + (*m)[0].str() + " (name a file or a §)");
            }
        }
    }
    for (const auto& d : dead) UNSCOPED_INFO(d);
    CHECK(dead.empty());
}
