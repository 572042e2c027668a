// Every `rockdem` command written in the docs is one the command line accepts: its subcommand
// exists, each of its options is one that subcommand lists in its --help, and a configuration
// is passed as a file, never as inline JSON (the commands read files). Checked against the
// binary's own help, so a renamed or removed option fails here instead of in a reader's shell.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "../cli/shell_command.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kSource = ROCKDEM_SOURCE_DIR;

std::vector<fs::path> documents() {
    std::vector<fs::path> out = {kSource / "README.md", kSource / "deploy" / "README.md",
                                 kSource / "schema" / "README.md", kSource / "service" / "analysis" / "README.md",
                                 kSource / "tests" / "data" / "README.md"};
    for (const auto& e : fs::directory_iterator(kSource / "docs"))
        if (e.path().extension() == ".md") out.push_back(e.path());
    return out;
}

std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) out.push_back(line);
    return out;
}

/// The lines of code blocks (indented by four spaces, or fenced), continuation lines joined.
std::vector<std::string> code_lines(const fs::path& doc) {
    std::ifstream in(doc);
    REQUIRE(in);
    std::vector<std::string> out;
    bool fenced = false, continued = false;
    for (std::string line; std::getline(in, line);) {
        if (line.rfind("```", 0) == 0) {
            fenced = !fenced;
            continue;
        }
        const bool code = fenced || line.rfind("    ", 0) == 0;
        if (!code) {
            continued = false;
            continue;
        }
        std::string text = line.substr(line.find_first_not_of(' ') == std::string::npos ? line.size()
                                                                                         : line.find_first_not_of(' '));
        const bool next = !text.empty() && text.back() == '\\';
        if (next) text.pop_back();
        if (continued && !out.empty())
            out.back() += " " + text;
        else
            out.push_back(text);
        continued = next;
    }
    return out;
}

/// The inline code spans of a document's prose that are rockdem commands (`rockdem stats --run 1`),
/// code blocks left out (code_lines has them).
std::vector<std::string> inline_commands(const fs::path& doc) {
    std::ifstream in(doc);
    REQUIRE(in);
    std::vector<std::string> out;
    bool fenced = false;
    const std::regex span(R"(`((?:build/service/)?rockdem [a-z][^`]*)`)");
    for (std::string line; std::getline(in, line);) {
        if (line.rfind("```", 0) == 0) fenced = !fenced;
        if (fenced || line.rfind("    ", 0) == 0) continue;
        for (auto it = std::sregex_iterator(line.begin(), line.end(), span); it != std::sregex_iterator(); ++it)
            out.push_back((*it)[1].str());
    }
    return out;
}

/// Shell words of one command line: quotes kept together (and removed), a comment cut off,
/// `|`, `;`, `&&`, `>`, `<` and `&` as words of their own.
std::vector<std::string> shell_words(const std::string& line) {
    std::vector<std::string> words;
    std::string word;
    bool has = false;
    char quote = 0;
    for (std::size_t i = 0; i < line.size(); ++i) {
        const char c = line[i];
        if (quote) {
            if (c == quote) quote = 0;
            else word += c;
        } else if (c == '\'' || c == '"') {
            quote = c;
            has = true;
        } else if (c == ' ' || c == '\t') {
            if (has) words.push_back(word);
            word.clear();
            has = false;
        } else if (c == '#' && !has) {
            break;
        } else if (c == '|' || c == ';' || c == '&' || c == '>' || c == '<') {
            if (has) words.push_back(word);
            word.clear();
            has = false;
            words.push_back(std::string(1, c));
        } else {
            word += c;
            has = true;
        }
    }
    if (has) words.push_back(word);
    return words;
}

bool is_rockdem(const std::string& word) {
    return word == "rockdem" || (word.size() > 8 && word.compare(word.size() - 8, 8, "/rockdem") == 0);
}

/// A word that may stand before the command itself: a variable setting, `sudo`, `time`, `env`,
/// `exec`, `nice` and its `-n N`.
bool is_prefix(const std::string& word) {
    static const std::set<std::string> words = {"sudo", "time", "env", "exec", "nice", "-n"};
    return words.count(word) || word.find('=') != std::string::npos ||
           (!word.empty() && std::all_of(word.begin(), word.end(), [](char c) { return std::isdigit(c) || c == '-'; }));
}

/// The argument lists of every rockdem invocation on a code line: where rockdem is the command
/// of a pipeline stage or list element (after `nice`, variable settings, …), not an argument.
std::vector<std::vector<std::string>> invocations(const std::string& line) {
    std::vector<std::vector<std::string>> out;
    const auto words = shell_words(line);
    auto separator = [](const std::string& w) { return w == "|" || w == ";" || w == "&" || w == ">" || w == "<"; };
    std::size_t i = 0;
    while (i < words.size()) {
        while (i < words.size() && (separator(words[i]) || is_prefix(words[i]))) ++i;
        if (i == words.size()) break;
        const bool ours = is_rockdem(words[i]);
        std::vector<std::string> args;
        for (++i; i < words.size() && !separator(words[i]); ++i) args.push_back(words[i]);
        if (ours) out.push_back(std::move(args));
        // past a redirection the next word is a file, not a command
        if (i < words.size() && (words[i] == ">" || words[i] == "<")) i += 2;
    }
    return out;
}

/// The subcommands `rockdem --help` lists.
std::set<std::string> subcommands() {
    const auto top = rockdem::test::run_shell(std::string("'") + ROCKDEM_BINARY + "' --help 2>&1");
    REQUIRE(top.code == 0);
    std::set<std::string> out = {"help"};  // `rockdem help CMD`, said in the usage line
    bool in_commands = false;
    for (const std::string& line : lines_of(top.out)) {
        if (line == "commands:") in_commands = true;
        else if (line.empty()) in_commands = false;
        else if (in_commands) out.insert(line.substr(2, line.find(' ', 2) - 2));
    }
    return out;
}

/// The options `rockdem <command> --help` lists, and the ones every command shares.
std::set<std::string> options_of(const std::string& command) {
    const auto help = rockdem::test::run_shell(std::string("'") + ROCKDEM_BINARY + "' " + command + " --help 2>&1");
    std::set<std::string> out = {"--help", "--version"};
    const std::regex option(R"(--[a-z][a-z0-9-]*)");
    bool in_options = false;
    for (const std::string& line : lines_of(help.out)) {
        if (line == "options:") in_options = true;
        if (!in_options || line.rfind("  --", 0) != 0) continue;
        std::smatch m;
        const std::string head = line.substr(2, line.find("  ", 2) - 2);  // "--x VALUE" or "--x, --y"
        for (auto it = std::sregex_iterator(head.begin(), head.end(), option); it != std::sregex_iterator(); ++it)
            out.insert(it->str());
    }
    return out;
}

}  // namespace

TEST_CASE("every rockdem command quoted in the prose of the docs names a subcommand and options the command line has",
          "[docs]") {
    const auto commands = subcommands();
    std::map<std::string, std::set<std::string>> options;
    const std::regex option(R"(--[a-z][a-z0-9-]*)");
    int checked = 0;
    for (const fs::path& doc : documents())
        for (const std::string& text : inline_commands(doc)) {
            INFO(doc.filename().string() << ": " << text);
            // "rockdem <command> ...": a synopsis may use [--x V], A|B and ..., so only the
            // command and the option names are read.
            const std::size_t start = text.find("rockdem ") + 8;
            const std::string command = text.substr(start, text.find(' ', start) - start);
            // A quoted log line ("rockdem serve: ...") or a name is not a command; a word that
            // is no subcommand but is followed by options is a wrong command.
            if (!std::regex_match(command, std::regex("[a-z-]+"))) continue;
            if (!commands.count(command)) {
                CHECK(text.find(" --") == std::string::npos);
                continue;
            }
            if (!options.count(command)) options[command] = options_of(command);
            for (auto it = std::sregex_iterator(text.begin(), text.end(), option); it != std::sregex_iterator(); ++it) {
                INFO("option " << it->str());
                CHECK(options[command].count(it->str()) == 1);
            }
            ++checked;
        }
    CHECK(checked >= 30);  // the scan really found the prose's commands
}

TEST_CASE("every rockdem command in the code blocks of the docs names a subcommand and options the command line has", "[docs]") {
    const auto commands = subcommands();
    REQUIRE(commands.size() >= 9);
    std::map<std::string, std::set<std::string>> options;
    int checked = 0;
    for (const fs::path& doc : documents())
        for (const std::string& line : code_lines(doc))
            for (const auto& args : invocations(line)) {
                INFO(doc.filename().string() << ": " << line);
                if (args.empty() || args[0].rfind("--", 0) == 0) continue;  // `rockdem --help`, `--version`
                const std::string& command = args[0];
                CHECK(commands.count(command) == 1);
                if (!commands.count(command)) continue;
                if (!options.count(command)) options[command] = options_of(command);
                for (std::size_t k = 1; k < args.size(); ++k) {
                    const std::string& a = args[k];
                    if (a.rfind("--", 0) == 0) {
                        const std::string name = a.substr(0, a.find('='));
                        INFO("option " << name);
                        CHECK(options[command].count(name) == 1);
                    } else {
                        INFO("argument " << a);
                        CHECK(a.front() != '{');  // a configuration is a file
                    }
                }
                ++checked;
            }
    CHECK(checked >= 15);  // the scan really found the docs' command blocks
}
