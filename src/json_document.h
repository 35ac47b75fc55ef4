// Parsing a JSON document that a user wrote (scene, transfer function, gradient opacity): every
// failure becomes one kdswap::Error line naming the document, never an escaping nlohmann
// exception (which would abort the rank).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace kdswap {

// The document in `text`; `what` names it in the message ("scene.json"). Malformed JSON:
// "WHAT: malformed JSON: parse error at line L, column C: …"; a number beyond double's range
// (1e400): "WHAT: malformed JSON: number overflow parsing '1e400'; expected a finite number".
nlohmann::json parseJsonDocument(const std::string& text, const std::string& what);

}  // namespace kdswap
