#pragma once
// Query parameters of one request, read strictly: every parameter must be one the route
// declares, appear once, and parse as its type within its range. Errors are collected (each
// naming its parameter) and thrown together as one 422 by finish().
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "config/run_config.hpp"

namespace rockdem::jobs {

/// The raw parameters as the transport decoded them (a name may repeat).
using QueryParams = std::multimap<std::string, std::string>;

class Query {
public:
    /// Unknown names (not in `allowed`) and repeated names are recorded as errors at once.
    Query(const QueryParams& params, const std::set<std::string>& allowed);

    /// An integer in [lo, hi]; `fallback` when absent.
    int64_t integer(const std::string& name, int64_t fallback, int64_t lo, int64_t hi);
    /// A finite number in (lo, hi] when lo_open, else [lo, hi]; nullopt when absent.
    std::optional<double> number(const std::string& name, double lo, double hi, bool lo_open = false);
    /// One of `choices`; `fallback` when absent.
    std::string choice(const std::string& name, const std::string& fallback, const std::vector<std::string>& choices);

    /// Free text of at most `max_length` bytes without control characters; `fallback` when absent.
    std::string text(const std::string& name, const std::string& fallback, std::size_t max_length);
    /// Records that a required parameter is absent (when it is).
    void require(const std::string& name, const std::string& what);

    /// Throws a 422 Problem listing every error; no-op when all parameters were good.
    void finish() const;

private:
    std::optional<std::string> raw(const std::string& name) const;
    void fail(const std::string& name, const std::string& message);

    const QueryParams& params_;
    std::vector<config::FieldError> errors_;
};

}  // namespace rockdem::jobs
