#include "store/records.hpp"

#include <array>
#include <stdexcept>
#include <utility>

namespace rockdem::store {

namespace {

template <class E, std::size_t N>
E parse(std::string_view text, const std::array<std::pair<E, const char*>, N>& table, const char* what) {
    for (const auto& [value, label] : table)
        if (text == label) return value;
    std::string valid;
    for (const auto& [value, label] : table) valid += (valid.empty() ? "" : ", ") + std::string(label);
    throw std::invalid_argument(std::string(what) + " '" + std::string(text) + "' is not one of " + valid);
}

template <class E, std::size_t N>
const char* label(E e, const std::array<std::pair<E, const char*>, N>& table) {
    for (const auto& [value, text] : table)
        if (value == e) return text;
    return "unknown";
}

constexpr std::array<std::pair<RunKind, const char*>, 2> kKinds{{
    {RunKind::simulated, "simulated"},
    {RunKind::imported, "imported"},
}};
constexpr std::array<std::pair<RunStatus, const char*>, 6> kStatuses{{
    {RunStatus::queued, "queued"},
    {RunStatus::running, "running"},
    {RunStatus::succeeded, "succeeded"},
    {RunStatus::failed, "failed"},
    {RunStatus::cancelled, "cancelled"},
    {RunStatus::interrupted, "interrupted"},
}};
constexpr std::array<std::pair<JobState, const char*>, 5> kStates{{
    {JobState::queued, "queued"},
    {JobState::running, "running"},
    {JobState::succeeded, "succeeded"},
    {JobState::failed, "failed"},
    {JobState::cancelled, "cancelled"},
}};

}  // namespace

const char* name(RunKind kind) { return label(kind, kKinds); }
const char* name(RunStatus status) { return label(status, kStatuses); }
const char* name(JobState state) { return label(state, kStates); }
RunKind parse_run_kind(std::string_view text) { return parse(text, kKinds, "run kind"); }
RunStatus parse_run_status(std::string_view text) { return parse(text, kStatuses, "run status"); }
JobState parse_job_state(std::string_view text) { return parse(text, kStates, "job state"); }

}  // namespace rockdem::store
