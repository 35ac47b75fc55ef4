// The number and field parsers of the whole project: whole-token numbers (the file headers'
// readers), comma-separated numbers from a flag, and strict JSON field access (unknown keys are
// typos, and typos must not pass silently). The throwing ones throw kdswap::Error with one line
// naming the flag or field and what was expected.
#pragma once

#include <glm/glm.hpp>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace kdswap {

// Whole-token numbers: "12" and "1.5e3" parse, "12x" and "" do not (no exception).
bool parseLong(const std::string& s, long long* v);
bool parseDouble(const std::string& s, double* v);

using Json = nlohmann::json;

// `count` finite numbers separated by commas; `shape` says what was expected ("x,y,z").
std::vector<double> parseNumbers(const std::string& text, const std::string& what,
                                 std::size_t count, const char* shape);
glm::dvec3 parseVec3(const std::string& text, const std::string& what);
double parseNumber(const std::string& text, const std::string& what, const char* expected);
int parseInt(const std::string& text, const std::string& what, const char* expected);

void checkKeys(const Json& object, const std::string& what,
               std::initializer_list<const char*> allowed);
void checkKeys(const Json& object, const std::string& what,
               const std::vector<std::string>& allowed);
double number(const Json& j, const std::string& what);
int integer(const Json& j, const std::string& what);
std::string string(const Json& j, const std::string& what);
bool boolean(const Json& j, const std::string& what);
glm::dvec3 vec3(const Json& j, const std::string& what);
// An array of `count` numbers.
std::vector<double> numbers(const Json& j, const std::string& what, std::size_t count,
                            const char* shape);

}  // namespace kdswap
