#pragma once
// Omori–Utsu sequences (docs/model.md §8.7): the rate K/(τ + c)^p of events a time τ after
// (aftershocks) or before (foreshocks, the inverse Omori law) a main event, stacked over main
// events and runs, fitted by maximum likelihood. Pure functions of plain values.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace rockdem::analysis {

/// One main event's sequence: the delays τ (> 0) of its events and the length of the window
/// [0, window] they were looked for in (windows may differ: they end at the next main event).
struct OmoriSequence {
    std::vector<double> tau;
    double window = 0;
    std::size_t main = 0;   ///< the main event's position among the events cut (to split by phase)
};

/// ∫_0^T (τ + c)^−p dτ, stable through p = 1.
double omori_integral(double T, double c, double p);

/// The maximum-likelihood Omori–Utsu law of stacked sequences: ln L = Σ_i ln λ(τ_i) −
/// Σ_j ∫_0^{T_j} λ, λ = K/(τ + c)^p, K per main event. K is profiled out (K = n / Σ_j I_j),
/// (p, ln c) by Nelder–Mead, p ∈ [0.05, 5], c ∈ [c_min, c_max]; errors from the inverse of the
/// observed information matrix in (K, p, c) (numerical second derivatives). A p or c at its
/// bound is flagged (the value is then no estimate and its error means little). None with
/// fewer than 10 events.
struct OmoriFit {
    double K = 0, K_err = 0, p = 0, p_err = 0, c = 0, c_err = 0;
    int64_t events = 0, sequences = 0;
    double log_likelihood = 0;
    bool converged = false;
    bool c_at_bound = false;
    bool p_at_bound = false;
};
std::optional<OmoriFit> fit_omori(std::span<const OmoriSequence> sequences, double c_min, double c_max);

/// The stacked rate per main event in log-spaced bins of τ (bins_per_decade, from tau_min to
/// the longest window): count / (Σ_j |bin ∩ [0, T_j]|), the exposure of every sequence that
/// covers the bin. Bins without exposure are left out.
struct RateBin {
    double tau = 0;          ///< geometric centre of the bin
    double lo = 0, hi = 0;
    double rate = 0;         ///< events per unit τ per main event
    double rate_err = 0;     ///< √count / exposure
    int64_t count = 0;
    double exposure = 0;     ///< Σ_j overlap of the bin with [0, T_j]
};
std::vector<RateBin> stacked_rate(std::span<const OmoriSequence> sequences, double tau_min, int bins_per_decade = 5);

/// An event of a catalogue for the sequences: start and end time, and whether it is a main event.
struct SequenceEvent {
    double t_first = 0, t_last = 0;
    bool main = false;
    bool counted = true;     ///< counted as an after-/foreshock (e.g. m ≥ mc)
};

/// Aftershocks: for each main event (events in time order), the counted events starting after
/// its last time, τ = t_first − main.t_last, within min(window, time to the next main event's
/// start). Foreshocks: the counted events ending before a main event starts, τ = main.t_first
/// − t_last, within min(window, time since the previous main event's end). Main events are
/// never counted in another's sequence; sequences of zero length are dropped.
std::vector<OmoriSequence> aftershock_sequences(std::span<const SequenceEvent> events, double window);
std::vector<OmoriSequence> foreshock_sequences(std::span<const SequenceEvent> events, double window);

}  // namespace rockdem::analysis
