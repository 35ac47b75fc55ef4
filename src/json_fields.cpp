// Strict JSON field access (see json_fields.h).
#include "src/json_fields.h"

#include <climits>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>

#include "src/log.h"

namespace kdswap {

void checkKeys(const Json& object, const std::string& what,
               const std::vector<std::string>& allowed) {
    if (!object.is_object()) throw Error(fmt(what, ": expected a JSON object"));
    for (const auto& item : object.items()) {
        bool known = false;
        for (const std::string& a : allowed) known = known || item.key() == a;
        if (!known) {
            std::string list;
            for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
            throw Error(fmt(what, ": unknown field '", item.key(), "'; expected one of ", list));
        }
    }
}

void checkKeys(const Json& object, const std::string& what,
               std::initializer_list<const char*> allowed) {
    checkKeys(object, what, std::vector<std::string>(allowed.begin(), allowed.end()));
}

double number(const Json& j, const std::string& what) {
    // nlohmann parses an out-of-range literal (1e400) as ±inf: not a number we can use.
    if (!j.is_number() || !std::isfinite(j.get<double>()))
        throw Error(fmt(what, ": expected a finite number"));
    return j.get<double>();
}

int integer(const Json& j, const std::string& what) {
    if (j.is_number_unsigned() && j.get<std::uint64_t>() <= static_cast<std::uint64_t>(INT_MAX))
        return static_cast<int>(j.get<std::uint64_t>());
    if (j.is_number_integer() && !j.is_number_unsigned() && j.get<std::int64_t>() >= INT_MIN &&
        j.get<std::int64_t>() <= INT_MAX)
        return static_cast<int>(j.get<std::int64_t>());
    throw Error(fmt(what, ": expected an integer"));
}

std::string string(const Json& j, const std::string& what) {
    if (!j.is_string()) throw Error(fmt(what, ": expected a string"));
    return j.get<std::string>();
}

bool boolean(const Json& j, const std::string& what) {
    if (!j.is_boolean()) throw Error(fmt(what, ": expected true or false"));
    return j.get<bool>();
}

glm::dvec3 vec3(const Json& j, const std::string& what) {
    if (!j.is_array() || j.size() != 3) throw Error(fmt(what, ": expected [x, y, z]"));
    return {number(j[0], what), number(j[1], what), number(j[2], what)};
}

std::vector<double> numbers(const Json& j, const std::string& what, std::size_t count,
                            const char* shape) {
    if (!j.is_array() || j.size() != count) throw Error(fmt(what, ": expected ", shape));
    std::vector<double> out;
    for (const Json& e : j) out.push_back(number(e, what));
    return out;
}

Json vec3Json(const glm::dvec3& v) { return Json::array({v.x, v.y, v.z}); }
Json vec3Json(const glm::vec3& v) { return Json::array({v.x, v.y, v.z}); }

}  // namespace kdswap
