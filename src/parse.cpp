// The number and field parsers (see parse.h).
#include "src/parse.h"

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "src/log.h"

namespace kdswap {

bool parseLong(const std::string& s, long long* v) {
    if (s.empty()) return false;
    char* end = nullptr;
    errno = 0;
    *v = std::strtoll(s.c_str(), &end, 10);
    return errno == 0 && *end == '\0';
}

bool parseDouble(const std::string& s, double* v) {
    if (s.empty()) return false;
    char* end = nullptr;
    *v = std::strtod(s.c_str(), &end);
    return *end == '\0';
}

std::vector<double> parseNumbers(const std::string& text, const std::string& what,
                                 std::size_t count, const char* shape) {
    std::vector<double> values;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
        double v = 0.0;
        if (!parseDouble(item, &v) || !std::isfinite(v))
            throw Error(fmt(what, " '", text, "': expected ", shape));
        values.push_back(v);
    }
    if (values.size() != count || (!text.empty() && text.back() == ','))
        throw Error(fmt(what, " '", text, "': expected ", shape));
    return values;
}

glm::dvec3 parseVec3(const std::string& text, const std::string& what) {
    const auto v = parseNumbers(text, what, 3, "three numbers x,y,z");
    return {v[0], v[1], v[2]};
}

double parseNumber(const std::string& text, const std::string& what, const char* expected) {
    return parseNumbers(text, what, 1, expected)[0];
}

int parseInt(const std::string& text, const std::string& what, const char* expected) {
    long long v = 0;
    if (!parseLong(text, &v) || v < INT32_MIN || v > INT32_MAX)
        throw Error(fmt(what, " '", text, "': expected ", expected));
    return static_cast<int>(v);
}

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

}  // namespace kdswap
