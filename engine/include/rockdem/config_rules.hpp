#pragma once
// The one validation of a RunConfig: every range a run needs, in one table (docs/model.md §13).
// The JSON reader (service/config), the benches, the ensembles and the engine's own entry points
// all check a configuration with check_run_config, so a configuration that passes is one the
// engine runs, and every refusal names the field before anything is prepared.
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "rockdem/params.hpp"

namespace rockdem {

/// One invalid field: `field` is the dotted path of the configuration ("sample.particles").
struct ConfigIssue {
    std::string field;
    std::string message;
};

/// The allowed values of one numeric field: lo..hi, each end open or closed.
struct FieldRange {
    const char* field;  ///< dotted path
    double lo;
    bool lo_open;
    double hi;
    bool hi_open;
    bool integer;       ///< whole numbers only
    const char* why;    ///< what the bounds protect, for the reference
    double (*get)(const RunConfig&);
    void (*set)(RunConfig&, double);
    /// False when the field's value is not used (Δt "auto", t_c "auto"); null = always.
    bool (*applies)(const RunConfig&) = nullptr;

    bool admits(double x) const;
    /// "[lo, hi)" with the numbers in short form.
    std::string interval() const;
};

/// Every numeric range, in the order of docs/model.md §13.
std::span<const FieldRange> field_ranges();
/// The row of one field, or null.
const FieldRange* find_field_range(std::string_view field);

/// Every problem of a configuration: the ranges of field_ranges() and the rules between fields
/// (radius_mode ≤ radius_ratio, sample files in pairs, the deposition method). Empty when valid.
std::vector<ConfigIssue> check_run_config(const RunConfig& config);
/// Throws std::invalid_argument listing every problem ("field: message; ...").
void require_valid(const RunConfig& config);

}  // namespace rockdem
