#pragma once
// An API failure as RFC 9457 problem details (application/problem+json): the HTTP status, a
// short title, a detail sentence and, for invalid input, every offending field. The service
// library throws it; the HTTP layer only serialises it.
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/run_config.hpp"
#include "store/store_error.hpp"

namespace rockdem::jobs {

struct Problem : std::runtime_error {
    Problem(int status, std::string title, const std::string& detail,
            std::vector<config::FieldError> errors = {});
    int status;
    std::string title;
    std::vector<config::FieldError> errors;
    /// Headers the answer carries besides the problem (Retry-After with a 429 or 503).
    std::vector<std::pair<std::string, std::string>> headers;
};

/// Most field errors an answer lists; the rest are counted in one last entry, so a body of
/// 90 000 unknown keys answers a few kilobytes, not megabytes.
inline constexpr std::size_t kMaxListedErrors = 50;
/// Longest detail or error message an answer carries; longer ones (a value echoed from the
/// request) are cut, marked with "…".
inline constexpr std::size_t kMaxMessageBytes = 512;

/// {"type", "title", "status", "detail", "errors": [{"field", "message"}]}, bounded as above.
nlohmann::json problem_json(const Problem& p);

/// `text` cut to at most `max_bytes` (on a UTF-8 character boundary), "…" marking a cut: how a
/// value from the request is quoted in a message.
std::string excerpt(const std::string& text, std::size_t max_bytes = 40);

/// 503 for a job queue without room (`detail` says how full); Retry-After: 60, since jobs
/// take minutes.
Problem queue_full(const std::string& detail);
/// 503 saying that `what` is at its limit of `limit` at once; Retry-After: `retry_seconds`.
Problem busy(const std::string& what, std::size_t limit, int retry_seconds = 1);

/// A store failure that is the machine's trouble (a full disk, a lock; store_unavailable) as
/// 503 with SQLite's words only and Retry-After: 10; nullopt for any other store failure (a
/// bug: the caller answers 500 and logs it).
std::optional<Problem> store_unavailable_problem(const store::StoreError& e);

/// 404 naming the kind of thing and the id asked for.
Problem not_found(const std::string& what, const std::string& id);
/// 422 for invalid fields (configuration or query parameters).
Problem unprocessable(const std::string& detail, std::vector<config::FieldError> errors);
/// 400 for a body that is not what the media type says (not JSON, not CSV).
Problem bad_request(const std::string& detail, std::vector<config::FieldError> errors = {});

}  // namespace rockdem::jobs
