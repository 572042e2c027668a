#pragma once
// The README's comparison "our exponents beside the paper's" (docs/model.md §8.1) as a Markdown
// table, read from a finished `stats` answer: nothing is recomputed, every number in the table
// is a number of the answer (or a ratio of two: shares, cutoffs in units of tc).
//
// Rows are pre-peak, as the paper's targets are, unless the row says otherwise; an answer
// without a pre phase (imported runs, or --phase all) uses "all" and says so in the caption.
// Columns: observable | ours | ± (bootstrap standard deviation) | xmin | n | paper. A fitted
// parameter that ended at its optimiser bound is marked "(at bound)" instead of being passed
// off as an estimate.
#include <nlohmann/json.hpp>
#include <string>

namespace rockdem::analysis {

/// The caption line and the table, each row ending in '\n'. Missing pieces (no fit, no post
/// phase, pooled runs with different tc) appear as "—".
std::string stats_markdown(const nlohmann::json& stats);

}  // namespace rockdem::analysis
