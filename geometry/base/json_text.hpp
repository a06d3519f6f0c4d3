// JSON text in and out: nlohmann-json's parser and serialiser, compiled once here (each unit that
// called them instantiated both: 1–2 s of compile per unit). No units. Thread-safety: pure
// functions.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>

namespace qsphere {

/// Parses JSON text as nlohmann::json::parse does (the same values, and a
/// nlohmann::json::parse_error, with its byte position, on malformed text).
nlohmann::json parse_json(std::string_view text);

/// The text of `j` as j.dump(indent) writes it: compact for indent < 0, else `indent` spaces per
/// level; no trailing newline.
std::string json_text(const nlohmann::json& j, int indent = -1);

}  // namespace qsphere
