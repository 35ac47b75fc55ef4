// Names of the render methods, classifications, projections and shading models, as the
// command line and the scene file spell them.
#include "src/render_style.h"

#include <iterator>

#include "src/log.h"

namespace kdswap {
namespace {

template <typename E, std::size_t N>
E parseName(const std::string& name, const std::string& what, const char* const (&names)[N]) {
    for (std::size_t i = 0; i < N; ++i)
        if (name == names[i]) return static_cast<E>(i);
    std::string list;
    for (std::size_t i = 0; i < N; ++i)
        list += std::string(i == 0 ? "" : i + 1 == N ? " or " : ", ") + "'" + names[i] + "'";
    throw Error(fmt(what, " '", name, "': expected ", list));
}

const char* const kMethods[] = {"raycast", "slice"};
const char* const kClassifications[] = {"post", "pre"};
const char* const kProjections[] = {"composite", "mip", "minip", "average"};
const char* const kShadings[] = {"none", "phong", "gooch"};
const char* const kFusions[] = {"alternate", "intermix", "weight", "channels", "priority"};

template <typename E, std::size_t N>
const char* nameOf(E value, const char* const (&names)[N]) {
    const auto i = static_cast<std::size_t>(value);
    return i < N ? names[i] : "?";
}

}  // namespace

const char* methodName(RenderMethod m) { return nameOf(m, kMethods); }
const char* classificationName(Classification c) { return nameOf(c, kClassifications); }
const char* projectionName(Projection p) { return nameOf(p, kProjections); }
const char* shadingName(Shading s) { return nameOf(s, kShadings); }
const char* fusionName(Fusion f) { return nameOf(f, kFusions); }

RenderMethod parseMethod(const std::string& name, const std::string& what) {
    return parseName<RenderMethod>(name, what, kMethods);
}
Classification parseClassification(const std::string& name, const std::string& what) {
    return parseName<Classification>(name, what, kClassifications);
}
Projection parseProjection(const std::string& name, const std::string& what) {
    return parseName<Projection>(name, what, kProjections);
}
Shading parseShading(const std::string& name, const std::string& what) {
    return parseName<Shading>(name, what, kShadings);
}

Fusion parseFusion(const std::string& name, const std::string& what) {
    return parseName<Fusion>(name, what, kFusions);
}

}  // namespace kdswap
