#include "store/records.hpp"

#include <array>
#include <stdexcept>
#include <string>

#include "rockdem/enum_names.hpp"

// The store's words (the runs.kind, runs.status and jobs.state columns, schema/README.md), one
// table per enum in the enum's order.
namespace rockdem {
template <>
struct EnumNames<store::RunKind> {
    static constexpr std::array<std::string_view, 2> names{"simulated", "imported"};
};
template <>
struct EnumNames<store::RunStatus> {
    static constexpr std::array<std::string_view, 6> names{"queued",    "running",   "succeeded",
                                                           "failed",    "cancelled", "interrupted"};
};
template <>
struct EnumNames<store::JobState> {
    static constexpr std::array<std::string_view, 5> names{"queued", "running", "succeeded", "failed", "cancelled"};
};
}  // namespace rockdem

namespace rockdem::store {

namespace {

template <class E>
E parse(std::string_view text, const char* what) {
    if (auto value = enum_from_name<E>(text)) return *value;
    std::string valid;
    for (const std::string& word : enum_names<E>()) valid += (valid.empty() ? "" : ", ") + word;
    throw std::invalid_argument(std::string(what) + " '" + std::string(text) + "' is not one of " + valid);
}

}  // namespace

const char* name(RunKind kind) { return c_name_of(kind); }
const char* name(RunStatus status) { return c_name_of(status); }
const char* name(JobState state) { return c_name_of(state); }
RunKind parse_run_kind(std::string_view text) { return parse<RunKind>(text, "run kind"); }
RunStatus parse_run_status(std::string_view text) { return parse<RunStatus>(text, "run status"); }
JobState parse_job_state(std::string_view text) { return parse<JobState>(text, "job state"); }

}  // namespace rockdem::store
