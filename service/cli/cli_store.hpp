#pragma once
// Options shared by the commands that read runs from the store (bursts, stats, import):
// --db, --run, --tc, --rc, validated into values or UsageError naming the option.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "args.hpp"
#include "store/store.hpp"

namespace rockdem::cli {

/// --db, default rockdem.sqlite in the working directory.
std::string db_path(const Args& args);
/// Opens the store named by --db read-write (for the bursts cache); a missing file is a usage
/// error rather than a new empty store.
store::Store open_existing_store(const Args& args);
/// --run ID, required, a positive integer.
int64_t required_run_id(const Args& args);
/// --run ID[,ID...], required: one run or an ensemble.
std::vector<int64_t> required_run_ids(const Args& args);
/// --tc T, optional; when given a finite number > 0.
std::optional<double> optional_tc(const Args& args);
/// --NAME L, optional; when given a finite number > 0 (a length: --rc, --link).
std::optional<double> optional_length(const Args& args, const std::string& name, const std::string& what);

}  // namespace rockdem::cli
