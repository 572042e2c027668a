#include "config_file.hpp"

#include <fstream>
#include <sstream>

#include "command.hpp"
#include "config/run_config.hpp"

namespace rockdem::cli {

LoadedConfig load_config_file(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw UsageError("cannot read configuration file '" + path + "'");
    std::stringstream text;
    text << in.rdbuf();
    try {
        LoadedConfig out;
        out.config = config::parse_run_config_text(text.str());
        out.canonical_json = config::to_json(out.config).dump();
        return out;
    } catch (const config::SyntaxError& e) {
        throw UsageError(path + ": " + e.what());
    } catch (const config::ValidationError& e) {
        std::string msg = path + ": invalid configuration";
        for (const auto& f : e.errors) msg += "\n  " + (f.field.empty() ? std::string("(document)") : f.field) + ": " + f.message;
        throw UsageError(msg);
    }
}

}  // namespace rockdem::cli
