#include "sample/radius_distribution.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "rockdem/config_rules.hpp"
#include "rockdem/prepare.hpp"

namespace rockdem {

namespace {
double std_normal_cdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

}  // namespace

RadiusDistribution::RadiusDistribution(const SampleParams& p) {
    // The ranges were checked with the configuration (config_rules.hpp).
    assert(p.radius_ratio > 1 && p.radius_mode > 0 && p.radius_sigma > 0);
    ratio_ = p.radius_ratio;
    sigma_ = p.radius_sigma;
    mu_shifted_ = std::log(p.radius_mode) + sigma_ * sigma_;
    phi_lo_ = std_normal_cdf((0.0 - mu_shifted_) / sigma_);
    phi_hi_ = std_normal_cdf((std::log(ratio_) - mu_shifted_) / sigma_);
    if (!(phi_hi_ - phi_lo_ > 1e-12))
        throw std::invalid_argument("sample.radius_mode = " + std::to_string(p.radius_mode) +
                                    " puts no probability on [1, radius_ratio]");
}

double RadiusDistribution::draw(Random& rng) const {
    const double y_max = std::log(ratio_);
    for (;;) {
        const double y = mu_shifted_ + sigma_ * rng.normal();
        if (y >= 0.0 && y <= y_max) return std::clamp(std::exp(y), 1.0, ratio_);
    }
}

double RadiusDistribution::cdf(double r) const {
    if (r <= 1.0) return 0.0;
    if (r >= ratio_) return 1.0;
    return (std_normal_cdf((std::log(r) - mu_shifted_) / sigma_) - phi_lo_) / (phi_hi_ - phi_lo_);
}

double RadiusDistribution::density(double r) const {
    if (r < 1.0 || r > ratio_) return 0.0;
    // d/dR of the CDF: φ((ln R − μ')/σ) / (σ R (Φ_hi − Φ_lo)).
    const double z = (std::log(r) - mu_shifted_) / sigma_;
    return std::exp(-0.5 * z * z) / (std::sqrt(2.0 * M_PI) * sigma_ * r * (phi_hi_ - phi_lo_));
}

std::vector<double> sample_radii(const SampleParams& p, uint64_t seed, std::size_t n) {
    RunConfig config;
    config.sample = p;
    require_valid(config);
    const RadiusDistribution dist(p);
    Random rng(seed);
    std::vector<double> r(n);
    for (auto& x : r) x = dist.draw(rng);
    return r;
}

}  // namespace rockdem
