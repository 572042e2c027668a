#include "jobs/problem.hpp"

#include <algorithm>

#include "store/store_error_public.hpp"

namespace rockdem::jobs {

Problem::Problem(int status_, std::string title_, const std::string& detail, std::vector<config::FieldError> errors_)
    : std::runtime_error(detail), status(status_), title(std::move(title_)), errors(std::move(errors_)) {}

std::string excerpt(const std::string& text, std::size_t max_bytes) {
    if (text.size() <= max_bytes) return text;
    std::size_t cut = max_bytes;
    // Back to the start of a UTF-8 character: a continuation byte has 10 in its top two bits.
    while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
    return text.substr(0, cut) + "\u2026";
}

nlohmann::json problem_json(const Problem& p) {
    nlohmann::json errors = nlohmann::json::array();
    const std::size_t listed = std::min(p.errors.size(), kMaxListedErrors);
    for (std::size_t k = 0; k < listed; ++k)
        errors.push_back({{"field", excerpt(p.errors[k].field, 200)}, {"message", excerpt(p.errors[k].message, kMaxMessageBytes)}});
    if (p.errors.size() > listed)
        errors.push_back({{"field", "errors"},
                          {"message", "and " + std::to_string(p.errors.size() - listed) + " more errors not listed"}});
    return {{"type", "about:blank"}, {"title", p.title}, {"status", p.status},
            {"detail", excerpt(p.what(), kMaxMessageBytes)}, {"errors", errors}};
}

std::optional<Problem> store_unavailable_problem(const store::StoreError& e) {
    if (!store::store_unavailable(e)) return std::nullopt;
    Problem p(503, "Service Unavailable", "the store cannot be used just now (" + e.sqlite_message() + "); retry later");
    p.headers.emplace_back("Retry-After", "10");
    return p;
}

Problem queue_full(const std::string& detail) {
    Problem p(503, "Service Unavailable", detail + "; retry when some have run");
    p.headers.emplace_back("Retry-After", "60");
    return p;
}

Problem busy(const std::string& what, std::size_t limit, int retry_seconds) {
    Problem p(503, "Service Unavailable",
              what + ": " + std::to_string(limit) + " at once is this server's limit; retry in " +
                  std::to_string(retry_seconds) + " s");
    p.headers.emplace_back("Retry-After", std::to_string(retry_seconds));
    return p;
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
