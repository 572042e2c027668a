#include "export/clamp_membership.hpp"

#include <algorithm>
#include <limits>

#include "config/run_config.hpp"

namespace rockdem::exporter {

std::optional<double> clamp_thickness_of(const std::string& run_config_json) {
    try {
        // The run happened: the limits of whoever submitted it do not apply any more.
        const config::Limits any{std::numeric_limits<int64_t>::max(), true};
        return config::parse_run_config_text(run_config_json, any, config::Origin::stored).loading.clamp_thickness;
    } catch (const std::exception&) {
        return std::nullopt;  // e.g. a configuration written by an older, incompatible version
    }
}

std::optional<std::vector<uint8_t>> clamp_membership(const Sample& s, double thickness) {
    if (!(thickness > 0) || s.size() == 0) return std::nullopt;
    double z_bottom = std::numeric_limits<double>::infinity();
    double z_top = -std::numeric_limits<double>::infinity();
    for (std::size_t q = 0; q < s.size(); ++q) {
        z_bottom = std::min(z_bottom, s.position[q].z - s.radius[q]);
        z_top = std::max(z_top, s.position[q].z + s.radius[q]);
    }
    std::vector<uint8_t> clamped(s.size(), 0);
    bool any_bottom = false, any_top = false;
    for (std::size_t q = 0; q < s.size(); ++q) {
        const bool bottom = s.position[q].z - s.radius[q] < z_bottom + thickness;
        const bool top = s.position[q].z + s.radius[q] > z_top - thickness;
        if (bottom && top) return std::nullopt;
        any_bottom = any_bottom || bottom;
        any_top = any_top || top;
        clamped[q] = bottom || top ? 1 : 0;
    }
    if (!any_bottom || !any_top) return std::nullopt;
    return clamped;
}

}  // namespace rockdem::exporter
