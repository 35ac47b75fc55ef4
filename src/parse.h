// The number parsers of the whole project: whole-token numbers (the file headers' readers) and
// comma-separated numbers from a flag. The throwing ones throw kdswap::Error with one line
// naming the flag and what was expected. JSON fields: src/json_fields.h.
#pragma once

#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace kdswap {

// Whole-token numbers: "12" and "1.5e3" parse, "12x" and "" do not (no exception).
bool parseLong(const std::string& s, long long* v);
bool parseDouble(const std::string& s, double* v);

// `count` finite numbers separated by commas; `shape` says what was expected ("x,y,z").
std::vector<double> parseNumbers(const std::string& text, const std::string& what,
                                 std::size_t count, const char* shape);
glm::dvec3 parseVec3(const std::string& text, const std::string& what);
double parseNumber(const std::string& text, const std::string& what, const char* expected);
int parseInt(const std::string& text, const std::string& what, const char* expected);

// Whether a spec names a shipped preset ("mri", "ramp") rather than a file: no '/' and no '.'.
bool isPresetName(const std::string& spec);

}  // namespace kdswap
