#pragma once
// The burst catalogue as docs/model.md spells it: JSON objects and CSV rows with the fields
// index, first_t, last_t, size, energy, duration, wait_before, wait_after, x, y, z, strain, phase,
// and the shape fields rg, clusters. Missing values (first/last waits, strain and phase of
// imported runs, shapes not computed, clusters without a linking length) are null / empty.
#include <nlohmann/json.hpp>
#include <ostream>
#include <span>

#include "analysis/bursts.hpp"

namespace rockdem::analysis {

nlohmann::json burst_to_json(const Burst& b);
nlohmann::json bursts_to_json(std::span<const Burst> bursts);

/// Header line plus one row per burst; numbers in their shortest round-trip form.
void write_bursts_csv(std::ostream& os, std::span<const Burst> bursts);
/// The two parts of write_bursts_csv, for a catalogue written piece by piece.
void write_bursts_csv_header(std::ostream& os);
void write_bursts_csv_rows(std::ostream& os, std::span<const Burst> bursts);

}  // namespace rockdem::analysis
