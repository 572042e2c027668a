#pragma once
// An API failure as RFC 9457 problem details (application/problem+json): the HTTP status, a
// short title, a detail sentence and, for invalid input, every offending field. The service
// library throws it; the HTTP layer only serialises it.
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/run_config.hpp"

namespace rockdem::jobs {

struct Problem : std::runtime_error {
    Problem(int status, std::string title, const std::string& detail,
            std::vector<config::FieldError> errors = {});
    int status;
    std::string title;
    std::vector<config::FieldError> errors;
};

/// {"type", "title", "status", "detail", "errors": [{"field", "message"}]}.
nlohmann::json problem_json(const Problem& p);

/// 404 naming the kind of thing and the id asked for.
Problem not_found(const std::string& what, const std::string& id);
/// 422 for invalid fields (configuration or query parameters).
Problem unprocessable(const std::string& detail, std::vector<config::FieldError> errors);
/// 400 for a body that is not what the media type says (not JSON, not CSV).
Problem bad_request(const std::string& detail, std::vector<config::FieldError> errors = {});

}  // namespace rockdem::jobs
