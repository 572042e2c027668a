#pragma once
// The configuration of a bench run, read like any other: a configuration file (`--config F`;
// without one the literal preset at N = 2000 on one thread), then `--set path=value` and the
// bench's short flags in order, all checked by the one configuration reader
// (service/config/run_config.hpp), so a bench refuses what `rockdem run` refuses.
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "config/overrides.hpp"
#include "config/run_config.hpp"

namespace rockdem::bench {

class BenchConfig {
public:
    /// A short flag: `--name value` sets `path`; with a fixed `value`, `--name` alone does.
    struct Flag {
        const char* name;
        const char* path;
        const char* value = nullptr;
    };

    explicit BenchConfig(std::vector<Flag> flags) : flags_(std::move(flags)) {}

    /// Takes `arg` (and its value, through `next`) when it is --config, --set or a short flag.
    template <class Next>
    bool take(const std::string& arg, Next&& next) {
        if (arg == "--config") {
            file_ = next();
            return true;
        }
        if (arg == "--set") {
            const std::string a = next();
            const auto eq = a.find('=');
            if (eq == std::string::npos) throw std::invalid_argument("--set " + a + ": expected path=value");
            sets_.emplace_back(a.substr(0, eq), a.substr(eq + 1));
            return true;
        }
        for (const Flag& f : flags_)
            if (arg == f.name) {
                sets_.emplace_back(f.path, f.value ? std::string(f.value) : next());
                return true;
            }
        return false;
    }

    /// The configuration, checked; throws std::invalid_argument naming every wrong field.
    RunConfig config() const {
        nlohmann::json doc = file_.empty() ? nlohmann::json{{"preset", "literal"},
                                                            {"threads", 1},
                                                            {"sample", {{"particles", 2000}}}}
                                           : read_file(file_);
        for (const auto& [path, value] : sets_) config::set_path(doc, path, value);
        try {
            return config::parse_run_config(doc);
        } catch (const config::ValidationError& e) {
            throw std::invalid_argument(e.what());
        }
    }

    /// The help lines of --config, --set and the short flags.
    std::string usage() const {
        std::string u = "  --config F          a run configuration (default: the literal preset, N = 2000, 1 thread)\n"
                        "  --set PATH=VALUE    change one field, e.g. --set loading.max_strain=0.01\n";
        for (const Flag& f : flags_)
            u += std::string("  ") + f.name + (f.value ? "" : " X") + "  = --set " + f.path + "=" +
                 (f.value ? f.value : "X") + "\n";
        return u;
    }

private:
    static nlohmann::json read_file(const std::string& path) {
        std::ifstream in(path);
        if (!in) throw std::invalid_argument("--config " + path + ": cannot open");
        std::stringstream text;
        text << in.rdbuf();
        nlohmann::json doc = nlohmann::json::parse(text.str(), nullptr, false);
        if (doc.is_discarded()) throw std::invalid_argument("--config " + path + ": not JSON");
        return doc;
    }

    std::vector<Flag> flags_;
    std::string file_;
    std::vector<std::pair<std::string, std::string>> sets_;
};

}  // namespace rockdem::bench
