#include "sample/radius_distribution.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "rockdem/prepare.hpp"

namespace rockdem {

namespace {
double std_normal_cdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

void require(bool ok, const char* field, double value, const char* range) {
    if (!ok)
        throw std::invalid_argument(std::string(field) + " = " + std::to_string(value) + " is out of range (" +
                                    range + ")");
}
}  // namespace

RadiusDistribution::RadiusDistribution(const SampleParams& p) {
    require(p.radius_ratio > 1 && std::isfinite(p.radius_ratio), "sample.radius_ratio", p.radius_ratio, "> 1");
    require(p.radius_mode > 0 && std::isfinite(p.radius_mode), "sample.radius_mode", p.radius_mode, "> 0");
    require(p.radius_sigma > 0 && std::isfinite(p.radius_sigma), "sample.radius_sigma", p.radius_sigma, "> 0");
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
    const RadiusDistribution dist(p);
    Random rng(seed);
    std::vector<double> r(n);
    for (auto& x : r) x = dist.draw(rng);
    return r;
}

}  // namespace rockdem
