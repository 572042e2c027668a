#pragma once
// The pure power law p(x) = x^-α / Z on x ≥ xmin, fitted as Clauset, Shalizi and Newman
// (SIAM Rev. 51, 661 (2009), arXiv:0706.1062) and the Python `powerlaw` package do:
// continuous data by the closed-form MLE α = 1 + n / Σ ln(x/xmin) (CSN eq. 3.1), integer data
// by maximising −n ln ζ(α, xmin) − α Σ ln x with the Hurwitz zeta (CSN eq. 3.5);
// σ = (α − 1)/√n as `powerlaw` reports it; xmin is the candidate minimising the
// Kolmogorov–Smirnov distance D between the tail's empirical and fitted CDFs (CSN §3.3).
#include <cstdint>
#include <span>
#include <vector>

namespace rockdem::analysis {

/// ζ(s, q) = Σ_{k≥0} (k + q)^-s for s > 1, q > 0 (Eigen's Cephes-based implementation).
double hurwitz_zeta(double s, double q);

struct PowerLawFit {
    double alpha = 0;        ///< α
    double sigma = 0;        ///< (α − 1)/√n
    double xmin = 0;
    double D = 0;            ///< KS distance of the tail to the fit
    int64_t n = 0;           ///< points ≥ xmin
    double log_likelihood = 0;
    bool discrete = false;
};

/// A sample sorted ascending with its logarithms and suffix sums, shared by every candidate
/// xmin of one scan. Values must be > 0 (and integers when discrete).
class SortedSample {
public:
    SortedSample(std::vector<double> values, bool discrete);
    std::span<const double> values() const { return x_; }
    std::span<const double> logs() const { return log_x_; }
    bool discrete() const { return discrete_; }
    std::size_t size() const { return x_.size(); }
    /// First index with x ≥ xmin.
    std::size_t lower(double xmin) const;
    /// Σ ln x over indices [from, n).
    double log_sum_from(std::size_t from) const { return suffix_log_[from]; }

private:
    std::vector<double> x_, log_x_, suffix_log_;
    bool discrete_;
};

/// MLE of α from the tail's size n and Σ ln x (continuous closed form; integer data by
/// Nelder–Mead on the zeta likelihood).
double power_law_alpha(double n, double log_sum, double xmin, bool discrete);

/// ln Z of x^-α on the tail: ln ζ(α, xmin) for integers, ln(xmin^{1−α}/(α − 1)) otherwise.
double power_law_log_normaliser(double alpha, double xmin, bool discrete);

/// MLE of α with the given xmin (no KS choice); includes D. Needs ≥ 2 points ≥ xmin.
PowerLawFit fit_power_law(const SortedSample& s, double xmin);

/// KS distance between the tail x ≥ xmin and the power law (α, xmin).
double ks_distance(const SortedSample& s, double xmin, double alpha);

struct XminScanOptions {
    int64_t min_tail = 50;       ///< candidates keep at least this many points in the tail
    int max_candidates = 120;    ///< more distinct values are thinned to log-spaced ones
};

struct XminScan {
    PowerLawFit best;                    ///< the fit at the KS-minimising xmin
    std::vector<PowerLawFit> candidates; ///< every candidate, ascending xmin: exponent vs xmin
};

/// CSN's xmin choice. Candidates are the distinct sample values with ≥ min_tail points at or
/// above them, thinned to max_candidates log-spaced values when there are more (for continuous
/// data every value is distinct, and scanning all of them would cost O(n²)).
/// Candidates lie below the largest value (a tail needs two distinct values). Throws
/// std::invalid_argument when fewer than min_tail (or 2) points are available or no candidate exists.
XminScan scan_xmin(const SortedSample& s, const XminScanOptions& options = {});

}  // namespace rockdem::analysis
