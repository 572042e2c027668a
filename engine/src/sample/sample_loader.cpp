// load_sample: a packing and its bonds from text files (the peer samples YADE and ESyS-Particle
// were timed on, tests/data/README.md), in any length unit, rescaled so min R = 1.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "rockdem/config_rules.hpp"
#include "rockdem/prepare.hpp"
#include "neighbor/pair_search.hpp"
#include "sample/bonding.hpp"

namespace rockdem {

namespace {

[[noreturn]] void fail(const std::string& file, int line, const std::string& what) {
    throw std::runtime_error(file + ":" + std::to_string(line) + ": " + what);
}

/// Text up to a '#' comment, and whether the line holds anything else.
std::string strip_comment(const std::string& line) {
    const auto hash = line.find('#');
    return hash == std::string::npos ? line : line.substr(0, hash);
}

bool blank(const std::string& s) { return s.find_first_not_of(" \t\r") == std::string::npos; }

/// Reads exactly `count` numbers; anything else on the line is an error.
template <class T>
bool read_fields(const std::string& text, T* out, int count) {
    std::istringstream in(text);
    for (int k = 0; k < count; ++k)
        if (!(in >> out[k])) return false;
    std::string rest;
    return !(in >> rest);
}

/// The optional header `# N <n> D <d> H <h> ...` of the peer files: container diameter/height.
void parse_header(const std::string& line, double& diameter, double& height) {
    std::istringstream in(line.substr(line.find('#') + 1));
    std::string key;
    while (in >> key) {
        double value;
        if ((key == "D" || key == "H") && (in >> value)) (key == "D" ? diameter : height) = value;
    }
}

}  // namespace

Sample load_sample(const std::string& particles_file, const std::string& beams_file, const BeamParams& beams) {
    RunConfig config;
    config.beams = beams;
    require_valid(config);
    std::ifstream pin(particles_file);
    if (!pin) throw std::runtime_error(particles_file + ": cannot open particle file (sample.file)");
    Sample s;
    std::unordered_map<int64_t, int32_t> index_of;
    double diameter = 0, height = 0;
    std::string line;
    int line_no = 0;
    while (std::getline(pin, line)) {
        ++line_no;
        if (line_no == 1 && line.find('#') != std::string::npos) parse_header(line, diameter, height);
        const std::string text = strip_comment(line);
        if (blank(text)) continue;
        double v[5];
        if (!read_fields(text, v, 5)) fail(particles_file, line_no, "expected `id x y z r`, got \"" + line + "\"");
        for (int k = 0; k < 5; ++k)
            if (!std::isfinite(v[k])) fail(particles_file, line_no, "non-finite number");
        if (v[0] != std::floor(v[0]) || v[0] < 0 || v[0] > 2147483647.0)
            fail(particles_file, line_no, "id " + std::to_string(v[0]) + " is not a non-negative integer");
        if (!(v[4] > 0)) fail(particles_file, line_no, "radius " + std::to_string(v[4]) + " must be > 0");
        const auto id = static_cast<int64_t>(v[0]);
        if (!index_of.emplace(id, static_cast<int32_t>(s.radius.size())).second)
            fail(particles_file, line_no, "duplicate particle id " + std::to_string(id));
        s.position.push_back({v[1], v[2], v[3]});
        s.radius.push_back(v[4]);
    }
    if (s.radius.size() < 2) throw std::runtime_error(particles_file + ": fewer than two particles");

    // Rescale so that the smallest radius is R_min = 1 and shift the base to z = 0.
    const double scale = 1.0 / *std::min_element(s.radius.begin(), s.radius.end());
    double z_min = std::numeric_limits<double>::max(), z_max = -z_min, rho_max = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        s.position[i] *= scale;
        s.radius[i] *= scale;
        z_min = std::min(z_min, s.position[i].z - s.radius[i]);
        z_max = std::max(z_max, s.position[i].z + s.radius[i]);
        rho_max = std::max(rho_max, std::hypot(s.position[i].x, s.position[i].y) + s.radius[i]);
    }
    const bool header_base_zero = diameter > 0 && height > 0;
    const double shift = header_base_zero ? 0.0 : z_min;
    for (auto& p : s.position) p.z -= shift;
    // Container: from the header when present, else the bounding cylinder about the z axis.
    s.diameter = diameter > 0 ? diameter * scale : 2.0 * rho_max;
    s.height = height > 0 ? height * scale : z_max - z_min;

    std::ifstream bin(beams_file);
    if (!bin) throw std::runtime_error(beams_file + ": cannot open beam file (sample.beams_file)");
    line_no = 0;
    std::vector<std::pair<CandidatePair, int>> pairs;  // with the line that defined it
    while (std::getline(bin, line)) {
        ++line_no;
        const std::string text = strip_comment(line);
        if (blank(text)) continue;
        int64_t v[2];
        if (!read_fields(text, v, 2)) fail(beams_file, line_no, "expected `i j`, got \"" + line + "\"");
        const auto a = index_of.find(v[0]), b = index_of.find(v[1]);
        if (a == index_of.end()) fail(beams_file, line_no, "unknown particle id " + std::to_string(v[0]));
        if (b == index_of.end()) fail(beams_file, line_no, "unknown particle id " + std::to_string(v[1]));
        if (a->second == b->second) fail(beams_file, line_no, "beam joins particle " + std::to_string(v[0]) + " to itself");
        pairs.push_back({{std::min(a->second, b->second), std::max(a->second, b->second)}, line_no});
    }
    std::sort(pairs.begin(), pairs.end(), [](const auto& x, const auto& y) {
        return x.first < y.first || (x.first == y.first && x.second < y.second);
    });
    for (std::size_t k = 1; k < pairs.size(); ++k)
        if (pairs[k].first == pairs[k - 1].first)
            fail(beams_file, pairs[k].second, "duplicate beam (first given on line " + std::to_string(pairs[k - 1].second) + ")");
    s.bonds.reserve(pairs.size());
    for (const auto& [p, ln] : pairs) s.bonds.push_back(make_bond(p.i, p.j, s.position, s.radius, beams.radius_factor));
    s.figures.method = "file";
    return s;
}

}  // namespace rockdem
