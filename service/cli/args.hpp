#pragma once
// Minimal, strict command-line parsing: `--name value`, `--name=value`, boolean `--flag`,
// positionals. Anything unknown is a usage error naming the argument.
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace rockdem::cli {

struct OptionSpec {
    std::string name;        ///< without the leading dashes
    bool takes_value = true;
    std::string help;
};

class Args {
public:
    /// Throws UsageError on unknown options, a missing value, or too many positionals.
    static Args parse(const std::vector<std::string>& argv, const std::vector<OptionSpec>& specs,
                      int max_positionals);

    bool has(const std::string& name) const { return values_.count(name) > 0; }
    std::optional<std::string> get(const std::string& name) const;
    std::string get_or(const std::string& name, const std::string& fallback) const;
    /// Integer option in [lo, hi]; throws UsageError naming the option otherwise.
    long long get_int(const std::string& name, long long fallback, long long lo, long long hi) const;
    double get_double(const std::string& name, double fallback, double lo, double hi) const;
    const std::vector<std::string>& positionals() const { return positionals_; }

private:
    std::map<std::string, std::string> values_;
    std::vector<std::string> positionals_;
};

}  // namespace rockdem::cli
