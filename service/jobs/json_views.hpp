#pragma once
// The JSON answers of the API built from store records: one function per resource, so the
// same shape is served by every route that shows it. Absent values are null, never omitted.
#include <optional>

#include <nlohmann/json.hpp>

#include "store/records.hpp"

namespace rockdem::jobs {

/// {"id", "state", "run_id", "progress": {"phase", "step", "strain", "fraction"}, "error",
///  "config", "created_at", "started_at", "finished_at", "attempts", "cancel_requested"}.
nlohmann::json job_json(const store::JobRecord& job);

/// A run summary: configuration, sample figures, peak, counts of break events and bursts at
/// the run's tc (`bursts` null while the count is unknown, i.e. while the run is running).
nlohmann::json run_json(const store::RunRecord& run, const std::optional<store::SampleRecord>& sample,
                        std::optional<int64_t> bursts);

nlohmann::json event_json(const store::StoredBreak& e);
nlohmann::json curve_point_json(const store::CurveRow& c);

}  // namespace rockdem::jobs
