#include "analysis/onset.hpp"

#include <algorithm>
#include <cmath>

namespace rockdem::analysis {

int64_t onset_breaks_needed(int64_t pre_peak_breaks) {
    const auto fraction = static_cast<int64_t>(std::ceil(kOnsetFraction * static_cast<double>(pre_peak_breaks)));
    return std::max({kOnsetRank, fraction, int64_t{1}});
}

std::optional<Onset> find_onset(std::span<const EventPoint> first_breaks, int64_t pre_peak_breaks) {
    if (first_breaks.empty() || !std::isfinite(first_breaks.front().strain)) return std::nullopt;
    auto strain_of = [&](int64_t rank) {  // 1-based
        return rank >= 1 && rank <= static_cast<int64_t>(first_breaks.size()) ? first_breaks[rank - 1].strain
                                                                               : std::numeric_limits<double>::quiet_NaN();
    };
    Onset o;
    o.pre_peak_breaks = pre_peak_breaks;
    o.first_strain = strain_of(1);
    o.rank_strain = strain_of(kOnsetRank);
    o.fraction_break = std::max<int64_t>(1, static_cast<int64_t>(std::ceil(kOnsetFraction * static_cast<double>(pre_peak_breaks))));
    o.fraction_strain = strain_of(o.fraction_break);
    return o;
}

nlohmann::json onset_json(const std::optional<Onset>& o) {
    if (!o) return nullptr;
    auto f = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
    return {{"first_break_strain", f(o->first_strain)}, {"fifth_break_strain", f(o->rank_strain)},
            {"fraction", kOnsetFraction},               {"fraction_break", o->fraction_break},
            {"fraction_break_strain", f(o->fraction_strain)}, {"pre_peak_breaks", o->pre_peak_breaks}};
}

}  // namespace rockdem::analysis
