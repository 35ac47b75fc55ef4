// The CPU reference's per-point styles (see reference_styles.h). Nothing here is shared with
// the GPU shaders.
#include "src/reference_styles.h"

#include <algorithm>
#include <cmath>

namespace kdswap::reference {

glm::dvec3 shade(const VolumeStyle& style, Shading shading, const glm::dvec3& c, bool hasNormal,
                 glm::dvec3 n, const glm::dvec3& view) {
    if (shading == Shading::None) return c;
    const Lighting& l = style.lighting;
    // A headlight sits at the eye (VTK's): towards it is the view direction of the ray.
    const glm::dvec3 light = l.headlight ? view : glm::normalize(glm::dvec3(l.direction));
    const glm::dvec3 half = glm::normalize(light + view);
    double nl = 1.0, nh = 0.0;
    if (hasNormal) {
        if (glm::dot(n, view) < 0.0) n = -n;
        nl = glm::dot(n, light);
        nh = std::max(glm::dot(n, half), 0.0);
    }
    const double spec =
        hasNormal && l.specular > 0.0f ? l.specular * std::pow(nh, l.shininess) : 0.0;
    glm::dvec3 out;
    if (shading == Shading::Phong) {
        out = c * (double(l.ambient) + double(l.diffuse) * std::max(nl, 0.0)) + spec;
    } else {
        const GoochTone& g = style.gooch;
        const double w = 0.5 * (1.0 + nl);
        const glm::dvec3 cool = glm::dvec3(g.cool) + double(g.alpha) * c;
        const glm::dvec3 warm = glm::dvec3(g.warm) + double(g.beta) * c;
        out = w * warm + (1.0 - w) * cool + spec;
    }
    return glm::clamp(out, 0.0, 1.0);
}

glm::dvec3 styledColour(const VolumeStyle& st, const glm::dvec3& c, const glm::dvec3& g,
                        double epsilon, const glm::dvec3& view) {
    const double gm = glm::length(g);
    const bool hasNormal = gm > epsilon;
    const glm::dvec3 n = hasNormal ? -g / gm : glm::dvec3(0.0);
    glm::dvec3 colour = shade(st, st.shading, c, hasNormal, n, view);
    if (st.silhouettes.enabled && hasNormal) {
        const Silhouettes& s = st.silhouettes;
        const double e =
            std::clamp(s.sharpness * (1.0 - std::abs(glm::dot(n, view)) / s.threshold), 0.0, 1.0);
        const double m = std::clamp(2.0 * gm / s.gradient - 1.0, 0.0, 1.0);
        colour = glm::mix(colour, glm::dvec3(s.colour), e * m);
    }
    return colour;
}

glm::dvec3 litSurface(const VolumeStyle& style, const glm::dvec3& c, const glm::dvec3& normal,
                      const glm::dvec3& view, Shading shading) {
    const double len = glm::length(normal);
    return shade(style, shading, c, len > 0.0, len > 0.0 ? normal / len : normal, view);
}

double stepOpacity(const VolumeStyle& style, double alpha, double exponent) {
    return 1.0 - std::pow(1.0 - alpha, exponent * double(style.density));
}

void depthCue(const DepthCue& dc, double t, glm::dvec3* colour, double* alpha) {
    const double d = std::clamp((t - dc.near) / (dc.far - dc.near), 0.0, 1.0);
    const glm::dvec3 tint = glm::mix(glm::dvec3(dc.nearColour), glm::dvec3(dc.farColour), d);
    *colour *= glm::mix(glm::dvec3(1.0), tint, double(dc.strength));
    *alpha *= 1.0 - dc.strength * d;
}

}  // namespace kdswap::reference
