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

bool isPresetName(const std::string& spec) {
    return spec.find('/') == std::string::npos && spec.find('.') == std::string::npos;
}

}  // namespace kdswap
