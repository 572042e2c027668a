#include "args.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "command.hpp"

namespace rockdem::cli {

namespace {
/// A range bound as a reader writes it: 1e+300, 0.5, 1024 — not 301 digits of std::to_string.
std::string compact(double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", x);
    return buf;
}
}  // namespace

Args Args::parse(const std::vector<std::string>& argv, const std::vector<OptionSpec>& specs,
                 int max_positionals) {
    Args out;
    for (std::size_t k = 0; k < argv.size(); ++k) {
        const std::string& a = argv[k];
        if (a.size() > 2 && a.rfind("--", 0) == 0) {
            std::string name = a.substr(2), value;
            bool inline_value = false;
            if (auto eq = name.find('='); eq != std::string::npos) {
                value = name.substr(eq + 1);
                name = name.substr(0, eq);
                inline_value = true;
            }
            const OptionSpec* spec = nullptr;
            for (const auto& s : specs)
                if (s.name == name) spec = &s;
            if (!spec) throw UsageError("unknown option --" + name);
            if (spec->takes_value && !inline_value) {
                if (k + 1 >= argv.size()) throw UsageError("option --" + name + " needs a value");
                value = argv[++k];
            } else if (!spec->takes_value && inline_value) {
                throw UsageError("option --" + name + " takes no value");
            }
            out.values_[name] = value;
        } else {
            if (static_cast<int>(out.positionals_.size()) >= max_positionals)
                throw UsageError("unexpected argument '" + a + "'");
            out.positionals_.push_back(a);
        }
    }
    return out;
}

std::optional<std::string> Args::get(const std::string& name) const {
    auto it = values_.find(name);
    if (it == values_.end()) return std::nullopt;
    return it->second;
}

std::string Args::get_or(const std::string& name, const std::string& fallback) const {
    return get(name).value_or(fallback);
}

long long Args::get_int(const std::string& name, long long fallback, long long lo, long long hi) const {
    auto v = get(name);
    if (!v) return fallback;
    errno = 0;
    char* end = nullptr;
    long long x = std::strtoll(v->c_str(), &end, 10);
    if (v->empty() || *end != '\0' || errno == ERANGE)
        throw UsageError("--" + name + ": '" + *v + "' is not an integer");
    if (x < lo || x > hi)
        throw UsageError("--" + name + ": " + *v + " is out of range [" + compact(lo) + ", " + compact(hi) + "]");
    return x;
}

double Args::get_double(const std::string& name, double fallback, double lo, double hi) const {
    auto v = get(name);
    if (!v) return fallback;
    char* end = nullptr;
    double x = std::strtod(v->c_str(), &end);
    if (v->empty() || *end != '\0' || !std::isfinite(x))
        throw UsageError("--" + name + ": '" + *v + "' is not a number");
    if (x < lo || x > hi)
        throw UsageError("--" + name + ": " + *v + " is out of range [" + compact(lo) + ", " + compact(hi) + "]");
    return x;
}

}  // namespace rockdem::cli
