#include "jobs/problem.hpp"

namespace rockdem::jobs {

Problem::Problem(int status_, std::string title_, const std::string& detail, std::vector<config::FieldError> errors_)
    : std::runtime_error(detail), status(status_), title(std::move(title_)), errors(std::move(errors_)) {}

nlohmann::json problem_json(const Problem& p) {
    nlohmann::json errors = nlohmann::json::array();
    for (const auto& e : p.errors) errors.push_back({{"field", e.field}, {"message", e.message}});
    return {{"type", "about:blank"}, {"title", p.title}, {"status", p.status}, {"detail", p.what()}, {"errors", errors}};
}

Problem not_found(const std::string& what, const std::string& id) {
    return Problem(404, "Not Found", "no " + what + " with id " + id);
}

Problem unprocessable(const std::string& detail, std::vector<config::FieldError> errors) {
    return Problem(422, "Unprocessable Content", detail, std::move(errors));
}

Problem bad_request(const std::string& detail, std::vector<config::FieldError> errors) {
    return Problem(400, "Bad Request", detail, std::move(errors));
}

}  // namespace rockdem::jobs
