#include "config/overrides.hpp"

#include <stdexcept>

namespace rockdem::config {

void set_path(nlohmann::json& doc, const std::string& path, const std::string& value) {
    if (path.empty() || path.front() == '.' || path.back() == '.' || path.find("..") != std::string::npos)
        throw std::invalid_argument("--set " + path + ": expected a dotted field path such as loading.max_strain");
    if (!doc.is_object()) throw std::invalid_argument("--set " + path + ": the configuration is not a JSON object");
    nlohmann::json* at = &doc;
    std::size_t start = 0;
    for (std::size_t dot; (dot = path.find('.', start)) != std::string::npos; start = dot + 1) {
        at = &(*at)[path.substr(start, dot - start)];
        if (at->is_null()) *at = nlohmann::json::object();
        if (!at->is_object())
            throw std::invalid_argument("--set " + path + ": " + path.substr(0, dot) + " is not an object");
    }
    nlohmann::json parsed = nlohmann::json::parse(value, nullptr, false);
    (*at)[path.substr(start)] = parsed.is_discarded() ? nlohmann::json(value) : std::move(parsed);
}

void apply_override(nlohmann::json& doc, const std::string& assignment) {
    const auto eq = assignment.find('=');
    if (eq == std::string::npos)
        throw std::invalid_argument("--set " + assignment + ": expected path=value, e.g. loading.max_strain=0.01");
    set_path(doc, assignment.substr(0, eq), assignment.substr(eq + 1));
}

}  // namespace rockdem::config
