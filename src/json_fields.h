// Strict JSON field access for the scene, the control protocol and the tables: unknown keys
// are typos, and typos must not pass silently. Each accessor throws kdswap::Error with one line
// naming the field and what was expected. Only the forward declaration of nlohmann::json here:
// a file that reads or builds JSON values includes <nlohmann/json.hpp> itself.
#pragma once

#include <glm/glm.hpp>
#include <initializer_list>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace kdswap {

using Json = nlohmann::json;

void checkKeys(const Json& object, const std::string& what,
               std::initializer_list<const char*> allowed);
void checkKeys(const Json& object, const std::string& what,
               const std::vector<std::string>& allowed);
double number(const Json& j, const std::string& what);
int integer(const Json& j, const std::string& what);
std::string string(const Json& j, const std::string& what);
bool boolean(const Json& j, const std::string& what);
glm::dvec3 vec3(const Json& j, const std::string& what);
// The inverse, as the scene writers write a vector: [x, y, z].
Json vec3Json(const glm::dvec3& v);
Json vec3Json(const glm::vec3& v);
// An array of `count` numbers.
std::vector<double> numbers(const Json& j, const std::string& what, std::size_t count,
                            const char* shape);

}  // namespace kdswap
