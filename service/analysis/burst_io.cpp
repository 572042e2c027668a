#include "analysis/burst_io.hpp"

#include <cmath>
#include <iomanip>

namespace rockdem::analysis {

namespace {
nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
template <class T>
nlohmann::json optional_or_null(const std::optional<T>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }
}  // namespace

nlohmann::json burst_to_json(const Burst& b) {
    return {{"index", b.index},
            {"first_t", b.first_t},
            {"last_t", b.last_t},
            {"size", b.size},
            {"energy", b.energy},
            {"duration", b.duration},
            {"wait_before", optional_or_null(b.wait_before)},
            {"wait_after", optional_or_null(b.wait_after)},
            {"x", b.x},
            {"y", b.y},
            {"z", b.z},
            {"strain", number_or_null(b.strain)},
            {"phase", b.phase ? nlohmann::json(phase_name(*b.phase)) : nlohmann::json(nullptr)}};
}

nlohmann::json bursts_to_json(std::span<const Burst> bursts) {
    auto out = nlohmann::json::array();
    for (const auto& b : bursts) out.push_back(burst_to_json(b));
    return out;
}

void write_bursts_csv(std::ostream& os, std::span<const Burst> bursts) {
    os << "index,first_t,last_t,size,energy,duration,wait_before,wait_after,x,y,z,strain,phase\n";
    os << std::setprecision(17);
    for (const auto& b : bursts) {
        os << b.index << ',' << b.first_t << ',' << b.last_t << ',' << b.size << ',' << b.energy << ','
           << b.duration << ',';
        if (b.wait_before) os << *b.wait_before;
        os << ',';
        if (b.wait_after) os << *b.wait_after;
        os << ',' << b.x << ',' << b.y << ',' << b.z << ',';
        if (std::isfinite(b.strain)) os << b.strain;
        os << ',';
        if (b.phase) os << phase_name(*b.phase);
        os << '\n';
    }
}

}  // namespace rockdem::analysis
