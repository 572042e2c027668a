#pragma once
// A fitted parameter that ended at one of the optimiser's bounds. The fits map bounded
// parameters smoothly into their intervals, so an optimum "at" a bound is one within a small
// margin of it: the likelihood still rose towards the bound, the parameter is not resolved by
// the data, and the answer says so per fit instead of reporting the bound as an estimate.
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rockdem::analysis {

/// The smooth map of an unbounded optimiser coordinate into (0, 1), and its inverse (clamped
/// so that a value on a bound maps to a finite coordinate).
inline double logistic(double p) { return 1 / (1 + std::exp(-p)); }
inline double logit(double y) {
    y = std::clamp(y, 1e-9, 1 - 1e-9);
    return std::log(y / (1 - y));
}

struct BoundHit {
    std::string parameter;   ///< the answer's name: "cutoff", "shape", "sigma"
    bool upper = true;       ///< upper or lower bound
    double limit = 0;        ///< the bound, in the parameter's own unit
};

/// Appends a hit when `value` lies within `margin` of [lo, hi] (all in the optimiser's
/// bounded coordinate, e.g. ln x*), with `limit` the bound converted to the parameter's unit.
inline void check_bound(std::vector<BoundHit>& hits, const char* parameter, double value, double lo, double hi,
                        double margin, double limit_lo, double limit_hi) {
    if (value > hi - margin) hits.push_back({parameter, true, limit_hi});
    else if (value < lo + margin) hits.push_back({parameter, false, limit_lo});
}

/// [{"parameter", "bound": "upper"|"lower", "limit"}], empty when every parameter is interior.
inline nlohmann::json bound_hits_json(const std::vector<BoundHit>& hits) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& h : hits) a.push_back({{"parameter", h.parameter}, {"bound", h.upper ? "upper" : "lower"}, {"limit", h.limit}});
    return a;
}

/// True when `parameter` is among the hits.
inline bool hits_parameter(const std::vector<BoundHit>& hits, const std::string& parameter) {
    for (const auto& h : hits)
        if (h.parameter == parameter) return true;
    return false;
}

}  // namespace rockdem::analysis
