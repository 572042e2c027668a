#pragma once
// The paper's radius density (docs/model.md §1.1): p(R) ∝ exp[−(ln R − ln R̄)²/(2σ_R²)] on
// [1, R_max/R_min], WITHOUT the 1/R prefactor of the textbook log-normal. Equivalently
// ln R ~ Normal(ln R̄ + σ², σ²) truncated to [0, ln(R_max/R_min)], which is how it is sampled
// (rejection) and how its CDF is written in closed form.
#include <cstdint>

#include "rockdem/params.hpp"
#include "sample/random.hpp"

namespace rockdem {

class RadiusDistribution {
public:
    /// Throws std::invalid_argument naming sample.radius_ratio / radius_mode / radius_sigma.
    explicit RadiusDistribution(const SampleParams& p);
    double draw(Random& rng) const;
    double density(double r) const;  ///< normalised p(R) on [1, ratio]
    double cdf(double r) const;
    double r_max() const { return ratio_; }

private:
    double ratio_, mu_shifted_, sigma_, phi_lo_, phi_hi_;
};

}  // namespace rockdem
