#pragma once
// GET /openapi.json: the API described as OpenAPI 3.1, written by hand beside the routes.
#include <nlohmann/json.hpp>

namespace rockdem::jobs {

const nlohmann::json& openapi_document();

}  // namespace rockdem::jobs
