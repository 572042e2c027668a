#include "jobs/query.hpp"

#include <charconv>
#include <cmath>
#include <limits>

#include "jobs/problem.hpp"

namespace rockdem::jobs {

namespace {

/// Shortest text that reads back as `v` ("0", "1e-06", "2.5").
std::string short_number(double v) {
    char buf[32];
    auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
    return ec == std::errc() ? std::string(buf, ptr) : std::to_string(v);
}

}  // namespace

Query::Query(const QueryParams& params, const std::set<std::string>& allowed) : params_(params) {
    for (auto it = params.begin(); it != params.end(); it = params.upper_bound(it->first)) {
        if (!allowed.count(it->first)) {
            std::string known;
            for (const auto& a : allowed) known += (known.empty() ? "" : ", ") + a;
            fail(it->first, "unknown query parameter (accepted: " + (known.empty() ? "none" : known) + ")");
        } else if (params.count(it->first) > 1) {
            fail(it->first, "given more than once");
        }
    }
}

std::optional<std::string> Query::raw(const std::string& name) const {
    auto it = params_.find(name);
    if (it == params_.end()) return std::nullopt;
    return it->second;
}

void Query::fail(const std::string& name, const std::string& message) {
    errors_.push_back({name, message});
}

int64_t Query::integer(const std::string& name, int64_t fallback, int64_t lo, int64_t hi) {
    auto text = raw(name);
    if (!text) return fallback;
    int64_t value = 0;
    const char* end = text->data() + text->size();
    auto [ptr, ec] = std::from_chars(text->data(), end, value);
    if (ec != std::errc() || ptr != end || text->empty()) {
        fail(name, "must be an integer, got '" + excerpt(*text) + "'");
        return fallback;
    }
    if (value < lo || value > hi) {
        fail(name, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + excerpt(*text));
        return fallback;
    }
    return value;
}

std::optional<double> Query::number(const std::string& name, double lo, double hi, bool lo_open) {
    auto text = raw(name);
    if (!text) return std::nullopt;
    double value = 0;
    const char* end = text->data() + text->size();
    auto [ptr, ec] = std::from_chars(text->data(), end, value);
    if (ec != std::errc() || ptr != end || text->empty() || !std::isfinite(value)) {
        fail(name, "must be a finite number, got '" + excerpt(*text) + "'");
        return std::nullopt;
    }
    bool below = lo_open ? value <= lo : value < lo;
    if (below || value > hi) {
        // The largest double as an upper bound means "no bound": it is not printed (309 digits).
        std::string range = hi == std::numeric_limits<double>::max()
                                ? std::string(lo_open ? "> " : ">= ") + short_number(lo)
                                : "in " + std::string(lo_open ? "(" : "[") + short_number(lo) + ", " + short_number(hi) + "]";
        fail(name, "must be " + range + ", got " + excerpt(*text));
        return std::nullopt;
    }
    return value;
}

std::string Query::choice(const std::string& name, const std::string& fallback, const std::vector<std::string>& choices) {
    auto text = raw(name);
    if (!text) return fallback;
    for (const auto& c : choices)
        if (c == *text) return c;
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
    fail(name, "must be one of " + list + ", got '" + excerpt(*text) + "'");
    return fallback;
}

std::string Query::text(const std::string& name, const std::string& fallback, std::size_t max_length) {
    auto text = raw(name);
    if (!text) return fallback;
    bool clean = text->size() <= max_length && !text->empty();
    for (unsigned char c : *text) clean = clean && c >= 0x20 && c != 0x7f;
    if (!clean) {
        fail(name, "must be 1 to " + std::to_string(max_length) + " bytes without control characters");
        return fallback;
    }
    return *text;
}

void Query::require(const std::string& name, const std::string& what) {
    if (!params_.count(name)) fail(name, "required: " + what);
}

void Query::finish() const {
    if (!errors_.empty()) throw unprocessable("invalid query parameters", errors_);
}

}  // namespace rockdem::jobs
