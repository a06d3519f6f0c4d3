// JSON text in and out, compiled once. Thread-safety: pure functions.
#include "geometry/base/json_text.hpp"

#include <nlohmann/json.hpp>

namespace qsphere {

nlohmann::json parse_json(std::string_view text) { return nlohmann::json::parse(text); }

std::string json_text(const nlohmann::json& j, int indent) { return j.dump(indent); }

}  // namespace qsphere
