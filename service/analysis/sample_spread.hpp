#pragma once
// The spread of one quantity over the samples of an ensemble (one value per run): mean,
// sample standard deviation, median and range, as the precursors answer reports b, p and the
// forecast error across runs. Pure.
#include <cstdint>
#include <span>

namespace rockdem::analysis {

/// Over the finite values only (a run without an estimate gives NaN and is left out); `runs`
/// counts them. No value: every field NaN, runs = 0; one value: sd NaN.
struct SampleSpread {
    double mean = 0, sd = 0, median = 0, min = 0, max = 0;
    int64_t runs = 0;
};
SampleSpread sample_spread(std::span<const double> values);

/// The median of the finite values (NaN without one).
double finite_median(std::span<const double> values);

}  // namespace rockdem::analysis
