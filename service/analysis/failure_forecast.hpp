#pragma once
// The failure forecast method (Voight 1988; docs/model.md §8.7): near failure the event rate
// grows as dΩ/dx ∝ (x_f − x)^{−1/(α−1)}; with α = 2 the inverse rate falls linearly to zero at
// the failure point x_f (x a loading time or strain). Inverse rates from windows of
// consecutive events, the linear fit on the points known at a moment, the forecast x_f with
// its error, the forecasts replayed along a run, and a naive forecast from the stress curve.
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "analysis/event_point.hpp"

namespace rockdem::analysis {

/// Inverse rate over disjoint windows of k intervals between consecutive events: events i..i+k
/// (sharing the end points) give (x_{i+k} − x_i)/k per event and (x_{i+k} − x_i)/Σ E per unit
/// energy (the events i+1..i+k), at x = (x_i + x_{i+k})/2. `x` ascending; `energy` may be empty.
struct InverseRatePoint {
    double x = 0;
    double x_first = 0, x_last = 0;    ///< the window; x_last is when the point becomes known
    double inverse_rate = 0;           ///< Δx per event
    double inverse_energy_rate = 0;    ///< Δx per unit energy (NaN without energies)
};
/// Throws std::invalid_argument for k < 1 or x not ascending.
std::vector<InverseRatePoint> inverse_rates(std::span<const double> x, std::span<const double> energy, int64_t k);

/// Least squares y = a + b x over `points` (y the inverse rate, or the energy one) and its
/// zero x_f = −a/b, with σ(x_f) by first-order propagation of the fit's covariance (residual
/// variance s², (n − 2) degrees of freedom). None with fewer than 3 points or b ≥ 0 (the
/// inverse rate is not falling: no failure ahead).
struct FailureForecast {
    double x_now = 0;               ///< x_last of the last point used
    double failure = 0, failure_err = 0;
    double slope = 0, intercept = 0;
    int64_t points = 0;
};
std::optional<FailureForecast> forecast_failure(std::span<const InverseRatePoint> points, bool energy = false);

/// The forecast made at every point j ≥ fit_points − 1 known before `actual` (x_last < actual),
/// from the last `fit_points` points up to j: error = failure − actual, lead = actual − x_now.
struct ReplayedForecast {
    double x_now = 0, lead = 0;
    std::optional<FailureForecast> forecast;   ///< none when the fit has no zero ahead
    std::optional<double> error;
    std::optional<double> naive;               ///< the naive forecast at the same moment
    std::optional<double> naive_error;
};
std::vector<ReplayedForecast> replay_forecasts(std::span<const InverseRatePoint> points, double actual, int64_t fit_points,
                                               bool energy = false);

/// How early a forecaster is reliable: over forecasts (lead ≥ 0, error; a NaN error is a
/// moment without a forecast and is skipped), the largest lead ℓ such that every forecast made
/// at a lead ≤ ℓ has |error| ≤ tolerance — from ℓ on, the forecast stays within tolerance up
/// to the failure. 0 when the latest forecast is already outside; none without a forecast.
struct LeadError {
    double lead = 0, error = 0;
};
std::optional<double> reliable_lead(std::span<const LeadError> forecasts, double tolerance);

/// Naive forecast of the stress peak: σ ≈ a + b ε + c ε² by least squares over the curve rows
/// with strain in [from, to]; the peak strain −b/(2c) when c < 0 and it lies no more than
/// (to − from) before `from`, else none (a maximum far behind the data is no forecast). Fewer
/// than 3 rows → none.
std::optional<double> naive_peak_forecast(std::span<const CurveRow> curve, double from, double to);

}  // namespace rockdem::analysis
