// CPU reference of the fused sample (docs/fusion.md): several volumes classified, styled and
// fused per sample in double precision, their isosurfaces composited nearest first, their
// projections fused as one unstyled sample (see reference_render.h). Nothing here is shared
// with the GPU shaders.
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "src/log.h"
#include "src/reference_ray.h"
#include "src/reference_render.h"

namespace kdswap {
namespace {

using namespace reference;  // the ray geometry (src/reference_ray.h)

// What the fused classification of one sample gives: straight colour, opacity, the largest
// classified opacity.
struct Fused {
    glm::dvec3 colour{0.0};
    double alpha = 0.0;
    double classified = 0.0;
};

// The ray of one pixel through the scene's box.
struct PixelRay {
    glm::dvec3 a{0.0}, b{0.0};  // p(t) = a + t·b
    glm::dvec3 view{0.0};       // towards the eye
    double stepScale = 1.0;
    long long k0 = 0, k1 = -1;  // the sample planes that may lie in the box
};

class FusedRenderer {
  public:
    FusedRenderer(const ReferenceParams& p, const std::vector<ReferenceLayer>& layers,
                  Fusion fusion)
        : p_(p), layers_(layers), fusion_(fusion), m_(static_cast<int>(layers.size())) {
        box_ = layers[0].worldBox;
        for (const ReferenceLayer& l : layers) {
            box_.lo = glm::min(box_.lo, l.worldBox.lo);
            box_.hi = glm::max(box_.hi, l.worldBox.hi);
        }
        frame_ = cameraFrame(p.camera, static_cast<double>(p.width) / p.height);
    }

    void render(int px, int py, Image& image) const {
        PixelRay ray;
        if (!rayOf(px, py, &ray)) return;
        glm::dvec4 out(0.0);
        float depth = kNoDepth;
        if (layers_[0].style.projection == Projection::Composite)
            composite(ray, &out, &depth);
        else
            project(ray, &out, &depth);
        image.at(px, py) = glm::vec4(out);
        if (p_.withDepth) image.depthAt(px, py) = depth;
    }

  private:
    const ReferenceLayer& layer(int i) const { return layers_[static_cast<std::size_t>(i)]; }

    bool rayOf(int px, int py, PixelRay* ray) const {
        const glm::dvec2 ndc = pixelNdc(px, py, p_.width, p_.height);
        ray->a = frame_.pointAt(ndc, 0.0);
        ray->b = frame_.pointAt(ndc, 1.0) - ray->a;
        double t0, t1;
        clipRay(box_, ray->a, ray->b, &t0, &t1);
        if (!frame_.orthographic) t0 = std::max(t0, 0.0);
        if (!(t0 <= t1)) return false;
        ray->view = -glm::normalize(ray->b);
        ray->stepScale = frame_.stepScale(ndc);
        const double ds = p_.sampleDistance;
        ray->k0 = static_cast<long long>(std::ceil(t0 / ds)) - 1;
        ray->k1 = static_cast<long long>(std::floor(t1 / ds)) + 1;
        return true;
    }

    // The field at a point, NaN outside the layer's box.
    double valueOf(const ReferenceLayer& l, const glm::dvec3& pt) const {
        return insideClosed(l.worldBox, pt) ? l.field(pt) : std::nan("");
    }

    // The gradient of a layer (a label map's: of its region) by central differences.
    glm::dvec3 gradientOf(const ReferenceLayer& l, const glm::dvec3& pt) const {
        glm::dvec3 g(0.0);
        for (int axis = 0; axis < 3; ++axis) {
            glm::dvec3 h(0.0);
            h[axis] = p_.gradientStep[axis];
            double f1 = l.field(pt + h), f0 = l.field(pt - h);
            if (l.label) f1 = f1 != 0.0 && std::isfinite(f1), f0 = f0 != 0.0 && std::isfinite(f0);
            if (!std::isfinite(f1 - f0)) return glm::dvec3(0.0);
            g[axis] = (f1 - f0) / (2.0 * p_.gradientStep[axis]);
        }
        return g;
    }

    // Layer i's classified colour at value vi (straight RGBA), weighted.
    glm::dvec4 classify(const ReferenceLayer& l, double vi, const std::vector<double>& v) const {
        glm::dvec4 e(0.0);
        if (l.label) {
            const long long label = std::llround(vi);
            if (label >= 0 && label < static_cast<long long>(l.labels.size()))
                e = glm::dvec4(l.labels[static_cast<std::size_t>(label)]);
        } else {
            e = glm::dvec4(l.tf.lookup(vi));
        }
        if (l.weightBy >= 0) {
            const double w = v[static_cast<std::size_t>(l.weightBy)];
            e.a *= std::isfinite(w) ? l.weight(w) : 0.0;
        }
        return e;
    }

    // The fused classification of values v (one a layer, NaN: none there) with opacity
    // exponent `exponent`, of layer `only` alone when ≥ 0, styled at point pt (view depth t)
    // or not.
    Fused fuse(const std::vector<double>& v, double exponent, int only, bool styled, double t,
               const glm::dvec3& pt, const glm::dvec3& view) const {
        glm::dvec3 sumC(0.0), bestC(0.0);
        double sumA = 0.0, transmit = 1.0, best = 0.0, bestAlpha = 0.0, classified = 0.0;
        for (int i = 0; i < m_; ++i) {
            const ReferenceLayer& l = layer(i);
            const double vi = v[static_cast<std::size_t>(i)];
            if ((only >= 0 && i != only) || !l.visible || !std::isfinite(vi)) continue;
            glm::dvec4 e = classify(l, vi, v);
            if (!(e.a > 0.0)) continue;
            glm::dvec3 colour(e);
            if (styled && (l.style.shading != Shading::None || l.style.silhouettes.enabled ||
                           l.style.gradientOpacity)) {
                const glm::dvec3 g = gradientOf(l, pt);
                if (l.style.gradientOpacity)
                    e.a *= double(l.gradientOpacity->lookup(glm::length(g)));
                colour = referenceStyled(l.style, colour, g, l.gradientEpsilon, view);
            }
            double alpha = referenceStepOpacity(l.style, e.a, exponent);
            if (styled && l.style.depthCue.enabled)
                referenceDepthCue(l.style.depthCue, t, &colour, &alpha);
            if (fusion_ == Fusion::Channels) {
                glm::dvec3 channel(0.0);
                channel[i] = 1.0;
                colour = channel * std::max({colour.r, colour.g, colour.b});
            }
            if (fusion_ == Fusion::Priority) {
                if (e.a > best) best = e.a, bestC = colour, bestAlpha = alpha;
                continue;
            }
            sumC += alpha * colour;
            sumA += alpha;
            transmit *= 1.0 - alpha;
            classified = std::max(classified, e.a);
        }
        if (fusion_ == Fusion::Priority) return {bestC, bestAlpha, best};
        return {sumA > 0.0 ? sumC / sumA : glm::dvec3(0.0), 1.0 - transmit, classified};
    }

    // The samples of the ray in the scene's box: each point's layer values, until `visit`
    // returns false.
    template <class Visit>
    void samples(const PixelRay& ray, const Visit& visit) const {
        const double ds = p_.sampleDistance;
        for (long long k = ray.k0; k <= ray.k1; ++k) {
            const double t = static_cast<double>(k) * ds;
            const glm::dvec3 pt = ray.a + t * ray.b;
            if ((!frame_.orthographic && t <= 0.0) || !insideClosed(box_, pt) || !kept(p_.clip, pt))
                continue;
            std::vector<double> v(static_cast<std::size_t>(m_));
            for (int i = 0; i < m_; ++i) v[static_cast<std::size_t>(i)] = valueOf(layer(i), pt);
            if (!visit(k, t, pt, v)) break;
        }
    }

    // Every visible layer's isosurfaces crossed between the samples (t − Δs, prev) and (t, v),
    // nearest first: bisection on its field, lit by its shading (none: Phong).
    std::vector<std::pair<double, glm::dvec4>> crossings(const PixelRay& ray, double t,
                                                         const std::vector<double>& prev,
                                                         const std::vector<double>& v) const {
        std::vector<std::pair<double, glm::dvec4>> hits;
        for (int i = 0; i < m_; ++i) {
            const ReferenceLayer& l = layer(i);
            const double v0 = prev[static_cast<std::size_t>(i)];
            const double v1 = v[static_cast<std::size_t>(i)];
            if (!l.visible || !std::isfinite(v0) || !std::isfinite(v1)) continue;
            for (int j = 0; j < l.style.isoCount; ++j) {
                const double w = l.style.iso[j].value;
                if ((v0 < w) == (v1 < w)) continue;
                double lo = t - p_.sampleDistance, hi = t;
                for (int it = 0; it < 60; ++it) {
                    const double mid = 0.5 * (lo + hi);
                    if ((l.field(ray.a + mid * ray.b) < w) == (v0 < w))
                        lo = mid;
                    else
                        hi = mid;
                }
                const double th = 0.5 * (lo + hi);
                if (!kept(p_.clip, ray.a + th * ray.b)) continue;
                VolumeStyle surface = l.style;
                if (surface.shading == Shading::None) surface.shading = Shading::Phong;
                surface.silhouettes.enabled = false;
                const glm::dvec4 c(l.style.iso[j].rgba);
                const glm::dvec3 g = gradientOf(l, ray.a + th * ray.b);
                hits.emplace_back(
                    th, glm::dvec4(referenceStyled(surface, glm::dvec3(c), g, 0.0, ray.view), c.a));
            }
        }
        std::sort(hits.begin(), hits.end(),
                  [](const auto& x, const auto& y) { return x.first < y.first; });
        return hits;
    }

    // Emission–absorption front to back, with the isosurfaces crossed between samples.
    void composite(const PixelRay& ray, glm::dvec4* outPtr, float* depthPtr) const {
        glm::dvec4& out = *outPtr;
        float& depth = *depthPtr;
        const double ds = p_.sampleDistance;
        // The previous sample (k − 1 when it was in the box and kept), for the isosurfaces
        // crossed since.
        std::vector<double> prev;
        long long prevK = 0;
        samples(ray,
                [&](long long k, double t, const glm::dvec3& pt, const std::vector<double>& v) {
                    if (!prev.empty() && prevK == k - 1)
                        for (const auto& [th, c] : crossings(ray, t, prev, v)) {
                            if (p_.withDepth && depth == kNoDepth && c.a >= p_.depthThreshold)
                                depth = static_cast<float>(th);
                            out += (1.0 - out.a) * glm::dvec4(glm::dvec3(c) * c.a, c.a);
                        }
                    prev = v;
                    prevK = k;
                    if (!(out.a < p_.earlyTermination)) return false;
                    // Alternating sampling: sample k is volume k mod M's, with the opacity of M
                    // steps.
                    const int only =
                        fusion_ == Fusion::Alternate ? static_cast<int>(((k % m_) + m_) % m_) : -1;
                    const double exponent =
                        ds * ray.stepScale / p_.opacityUnitDistance * (only >= 0 ? m_ : 1);
                    const Fused f = fuse(v, exponent, only, true, t, pt, ray.view);
                    if (f.alpha > 0.0) {
                        if (p_.withDepth && depth == kNoDepth && f.classified >= p_.depthThreshold)
                            depth = static_cast<float>(t);
                        out += (1.0 - out.a) * glm::dvec4(f.colour * f.alpha, f.alpha);
                    }
                    return out.a < p_.earlyTermination;
                });
    }

    // Each visible layer's values projected over the samples where some visible layer has one
    // (the average divides each sum by their count), then fused as one unstyled sample whose
    // opacities are the classified ones.
    void project(const PixelRay& ray, glm::dvec4* out, float* depth) const {
        const Projection projection = layers_[0].style.projection;
        const double init = projection == Projection::Mip     ? -kInf
                            : projection == Projection::Minip ? kInf
                                                              : 0.0;
        std::vector<double> acc(static_cast<std::size_t>(m_), init);
        std::vector<bool> seen(static_cast<std::size_t>(m_), false);
        long long count = 0;
        samples(ray, [&](long long, double t, const glm::dvec3& pt, const std::vector<double>& v) {
            bool any = false;
            for (int i = 0; i < m_; ++i) {
                const double vi = v[static_cast<std::size_t>(i)];
                if (!layer(i).visible || std::isnan(vi)) continue;
                any = true;
                double& ai = acc[static_cast<std::size_t>(i)];
                seen[static_cast<std::size_t>(i)] = true;
                ai = projection == Projection::Mip     ? std::max(ai, vi)
                     : projection == Projection::Minip ? std::min(ai, vi)
                                                       : ai + vi;
            }
            if (!any) return true;
            ++count;
            if (p_.withDepth && *depth == kNoDepth &&
                fuse(v, 1.0, -1, false, t, pt, ray.view).classified >= p_.depthThreshold)
                *depth = static_cast<float>(t);
            return true;
        });
        if (count == 0) return;
        std::vector<double> value(static_cast<std::size_t>(m_), std::nan(""));
        for (std::size_t i = 0; i < value.size(); ++i)
            if (projection == Projection::Average)
                value[i] = acc[i] / static_cast<double>(count);
            else if (seen[i])
                value[i] = acc[i];
        const Fused f = fuse(value, 1.0, -1, false, 0.0, glm::dvec3(0.0), ray.view);
        *out = glm::dvec4(f.colour * f.alpha, f.alpha);
    }

    const ReferenceParams& p_;
    const std::vector<ReferenceLayer>& layers_;
    Fusion fusion_;
    int m_;
    Box3d box_;
    CameraFrame frame_;
};

}  // namespace

Image renderReferenceFused(const ReferenceParams& p, const std::vector<ReferenceLayer>& layers,
                           Fusion fusion) {
    KDSWAP_CHECK(!layers.empty());
    const FusedRenderer renderer(p, layers, fusion);
    Image image(p.width, p.height, p.withDepth);
    for (int py = 0; py < p.height; ++py)
        for (int px = 0; px < p.width; ++px) renderer.render(px, py, image);
    return image;
}

}  // namespace kdswap
