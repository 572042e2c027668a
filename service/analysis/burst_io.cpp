#include "analysis/burst_io.hpp"

#include <cmath>
#include <charconv>

namespace rockdem::analysis {

namespace {
nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
// Times are steps for simulated runs: whole numbers print as integers, not as 12.0.
nlohmann::json time_json(double t) {
    if (t == std::floor(t) && std::abs(t) < 9.0e15) return nlohmann::json(static_cast<int64_t>(t));
    return nlohmann::json(t);
}
nlohmann::json optional_time(const std::optional<double>& v) { return v ? time_json(*v) : nlohmann::json(nullptr); }
}  // namespace

nlohmann::json burst_to_json(const Burst& b) {
    return {{"index", b.index},
            {"first_t", time_json(b.first_t)},
            {"last_t", time_json(b.last_t)},
            {"size", b.size},
            {"energy", b.energy},
            {"duration", time_json(b.duration)},
            {"wait_before", optional_time(b.wait_before)},
            {"wait_after", optional_time(b.wait_after)},
            {"x", b.x},
            {"y", b.y},
            {"z", b.z},
            {"strain", number_or_null(b.strain)},
            {"phase", b.phase ? nlohmann::json(phase_name(*b.phase)) : nlohmann::json(nullptr)},
            {"rg", b.rg ? nlohmann::json(*b.rg) : nlohmann::json(nullptr)},
            {"clusters", b.clusters ? nlohmann::json(*b.clusters) : nlohmann::json(nullptr)}};
}

nlohmann::json bursts_to_json(std::span<const Burst> bursts) {
    auto out = nlohmann::json::array();
    for (const auto& b : bursts) out.push_back(burst_to_json(b));
    return out;
}

namespace {
// The shortest text that reads back as the same double (std::to_chars), as JSON prints it.
struct Num {
    double v;
};
std::ostream& operator<<(std::ostream& os, Num n) {
    char buf[32];
    auto r = std::to_chars(buf, buf + sizeof buf, n.v);
    return os.write(buf, r.ptr - buf);
}
}  // namespace

void write_bursts_csv(std::ostream& os, std::span<const Burst> bursts) {
    write_bursts_csv_header(os);
    write_bursts_csv_rows(os, bursts);
}

void write_bursts_csv_header(std::ostream& os) {
    os << "index,first_t,last_t,size,energy,duration,wait_before,wait_after,x,y,z,strain,phase,rg,clusters\n";
}

void write_bursts_csv_rows(std::ostream& os, std::span<const Burst> bursts) {
    for (const auto& b : bursts) {
        os << b.index << ',' << Num{b.first_t} << ',' << Num{b.last_t} << ',' << b.size << ',' << Num{b.energy} << ','
           << Num{b.duration} << ',';
        if (b.wait_before) os << Num{*b.wait_before};
        os << ',';
        if (b.wait_after) os << Num{*b.wait_after};
        os << ',' << Num{b.x} << ',' << Num{b.y} << ',' << Num{b.z} << ',';
        if (std::isfinite(b.strain)) os << Num{b.strain};
        os << ',';
        if (b.phase) os << phase_name(*b.phase);
        os << ',';
        if (b.rg) os << Num{*b.rg};
        os << ',';
        if (b.clusters) os << *b.clusters;
        os << '\n';
    }
}

}  // namespace rockdem::analysis
