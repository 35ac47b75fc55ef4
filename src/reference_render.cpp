// The CPU reference renderer, one for one volume and for several: per pixel, the global sample
// planes that cut the ray inside the volumes' boxes and the kept region, each sample every
// volume classified, styled and opacity-corrected, then fused (docs/styles.md, docs/fusion.md),
// in double precision. Nothing here is shared with the GPU shaders.
#include "src/reference_render.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "src/log.h"
#include "src/reference_ray.h"
#include "src/reference_styles.h"

namespace kdswap {

ReferenceParams referenceParams(const RenderParams& params, glm::dvec3 gradientStep,
                                double sampleDistance) {
    ReferenceParams r;
    r.camera = params.camera;
    r.width = params.width;
    r.height = params.height;
    r.sampleDistance = sampleDistance > 0.0 ? sampleDistance : params.sampleDistance;
    r.opacityUnitDistance = params.opacityUnitDistance;
    r.withDepth = params.withDepth;
    r.depthThreshold = params.depthThreshold;
    r.classification = params.classification;
    r.earlyTermination = params.earlyTermination;
    r.gradientEpsilon = params.layers[0].gradientEpsilon;
    r.gradientStep = gradientStep;
    r.style = params.layers[0].style;
    r.clip = params.clip;
    return r;
}

namespace {

using namespace reference;  // the ray geometry and the styles

// The ray of one pixel through the volumes' boxes.
struct PixelRay {
    glm::dvec3 a{0.0}, b{0.0};   // p(t) = a + t·b
    double t0 = 0.0, t1 = -1.0;  // where it lies in the boxes
    glm::dvec3 view{0.0};        // towards the eye
    double stepScale = 1.0;
    long long k0 = 0, k1 = -1;  // the sample planes that may lie in the boxes
};

// A straight colour, its step's opacity and its classified opacity.
struct Shown {
    glm::dvec3 colour{0.0};
    double alpha = 0.0;
    double classified = 0.0;
};

class Renderer {
  public:
    Renderer(const ReferenceParams& p, const std::vector<ReferenceLayer>& layers, Fusion fusion)
        : p_(p), layers_(layers), fusion_(fusion), m_(static_cast<int>(layers.size())) {
        KDSWAP_CHECK(m_ > 0);
        box_ = layers[0].worldBox;
        for (const ReferenceLayer& l : layers) {
            box_.lo = glm::min(box_.lo, l.worldBox.lo);
            box_.hi = glm::max(box_.hi, l.worldBox.hi);
            if (l.style.gradientOpacity) KDSWAP_CHECK(l.gradientOpacity != nullptr);
        }
        // Pre-integration and capping are of one scalar volume (docs/fusion.md).
        if (p.classification == Classification::Pre) KDSWAP_CHECK(m_ == 1 && !layers[0].label);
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
        clipRay(box_, ray->a, ray->b, &ray->t0, &ray->t1);
        if (!frame_.orthographic) ray->t0 = std::max(ray->t0, 0.0);
        if (!(ray->t0 <= ray->t1)) return false;
        ray->view = -glm::normalize(ray->b);
        ray->stepScale = frame_.stepScale(ndc);
        const double ds = p_.sampleDistance;
        // One plane beyond each end: the inside test of samples() is the arbiter.
        ray->k0 = static_cast<long long>(std::ceil(ray->t0 / ds)) - 1;
        ray->k1 = static_cast<long long>(std::floor(ray->t1 / ds)) + 1;
        return true;
    }

    // The field of a layer at a point, NaN outside its box or where it is not finite.
    static double valueOf(const ReferenceLayer& l, const glm::dvec3& pt) {
        if (!insideClosed(l.worldBox, pt)) return std::nan("");
        const double v = l.field(pt);
        return std::isfinite(v) ? v : std::nan("");
    }

    // The gradient of a layer (a label map's: of its region) by central differences, world
    // units; a non-finite neighbour gives none.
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

    // Layer i's classified colour at value vi (straight RGBA), weighted by its weighting
    // layer's value in v.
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

    // The gradient's styles of layer l at one point for straight colour c: rgb shaded and
    // silhouetted, a the gradient-opacity factor (1 without).
    glm::dvec4 styledPoint(const ReferenceLayer& l, const glm::dvec3& c, const glm::dvec3& pt,
                           const glm::dvec3& view) const {
        const VolumeStyle& st = l.style;
        if (st.shading == Shading::None && !st.silhouettes.enabled && !st.gradientOpacity)
            return glm::dvec4(c, 1.0);
        const glm::dvec3 g = gradientOf(l, pt);
        const double factor =
            st.gradientOpacity ? double(l.gradientOpacity->lookup(glm::length(g))) : 1.0;
        return glm::dvec4(styledColour(st, c, g, l.gradientEpsilon, view), factor);
    }

    // The fused classification of values v (one a layer, NaN: none there), of layer `only`
    // alone when ≥ 0: each layer's step of opacity exponent `exponent`, styled at point pt
    // (view depth t) when `styled`, else its classified opacity as it is (a projection).
    Shown fuse(const std::vector<double>& v, double exponent, int only, bool styled, double t,
               const glm::dvec3& pt, const glm::dvec3& view) const {
        glm::dvec3 sumC(0.0), bestC(0.0);
        double sumA = 0.0, transmit = 1.0, best = 0.0, bestAlpha = 0.0, classified = 0.0;
        for (int i = 0; i < m_; ++i) {
            const ReferenceLayer& l = layer(i);
            const double vi = v[static_cast<std::size_t>(i)];
            if ((only >= 0 && i != only) || !l.visible || !std::isfinite(vi)) continue;
            const glm::dvec4 e = classify(l, vi, v);
            if (!(e.a > 0.0)) continue;
            glm::dvec3 colour(e);
            double alpha = e.a;
            if (styled) {
                const glm::dvec4 s = styledPoint(l, colour, pt, view);
                colour = glm::dvec3(s);
                alpha = stepOpacity(l.style, e.a, exponent) * s.a;
                if (l.style.depthCue.enabled) depthCue(l.style.depthCue, t, &colour, &alpha);
            }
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

    // The samples of the ray in the boxes and the kept region: each point's layer values,
    // until `visit` returns false.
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
    // nearest first: bisection on its field to double precision, lit by its shading (none:
    // Phong) and its own gradient, unsilhouetted.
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
                const glm::dvec4 c(l.style.iso[j].rgba);
                const glm::dvec3 g = gradientOf(l, ray.a + th * ray.b);
                hits.emplace_back(th, glm::dvec4(litSurface(l.style, glm::dvec3(c), -g, ray.view,
                                                            surfaceShading(l.style)),
                                                 c.a));
            }
        }
        std::sort(hits.begin(), hits.end(),
                  [](const auto& x, const auto& y) { return x.first < y.first; });
        return hits;
    }

    void accumulate(const glm::dvec3& colour, double alpha, double classified, double t,
                    glm::dvec4* out, float* depth) const {
        if (p_.withDepth && *depth == kNoDepth && classified >= p_.depthThreshold && alpha > 0.0)
            *depth = static_cast<float>(t);
        *out += (1.0 - out->a) * glm::dvec4(colour * alpha, alpha);
    }

    // The cap where the ray enters the kept region through a clip surface inside the volume
    // (one volume's: its transfer function, lit by its shading with the surface's normal).
    void cap(const PixelRay& ray, glm::dvec4* out, float* depth) const {
        const ReferenceLayer& l = layer(0);
        const KeptInterval k = keptInterval(p_.clip, ray.a, ray.b);
        const bool entersInside =
            k.in > ray.t0 && k.in <= ray.t1 && k.in <= k.out && (frame_.orthographic || k.in > 0.0);
        if (!entersInside) return;
        const double v = l.field(ray.a + k.in * ray.b);
        if (!std::isfinite(v)) return;
        const glm::vec4 c = l.tf.lookup(v);
        const double alpha = std::min(1.0, double(c.a) * p_.clip.capGain);
        if (alpha > 0.0)
            accumulate(litSurface(l.style, glm::dvec3(c), k.entryNormal, ray.view, l.style.shading),
                       alpha, alpha, k.in, out, depth);
    }

    // Emission–absorption front to back, with the isosurfaces crossed between samples.
    void composite(const PixelRay& ray, glm::dvec4* out, float* depth) const {
        const double ds = p_.sampleDistance;
        if (m_ == 1 && !layer(0).label && p_.clip.active() && p_.clip.capping) cap(ray, out, depth);
        // The previous sample (k − 1 when it was in the boxes and kept), for the isosurfaces
        // crossed since.
        std::vector<double> prev;
        long long prevK = 0;
        samples(ray,
                [&](long long k, double t, const glm::dvec3& pt, const std::vector<double>& v) {
                    if (!prev.empty() && prevK == k - 1)
                        for (const auto& [th, c] : crossings(ray, t, prev, v))
                            accumulate(glm::dvec3(c), c.a, c.a, th, out, depth);
                    prev = v;
                    prevK = k;
                    if (!(out->a < p_.earlyTermination)) return false;
                    if (p_.classification == Classification::Pre) {
                        if (std::isfinite(v[0])) segment(ray, t, pt, v[0], out, depth);
                        return out->a < p_.earlyTermination;
                    }
                    // Alternating sampling: sample k is volume k mod M's, with the opacity of M
                    // steps.
                    const int only =
                        fusion_ == Fusion::Alternate ? static_cast<int>(((k % m_) + m_) % m_) : -1;
                    const double exponent =
                        ds * ray.stepScale / p_.opacityUnitDistance * (only >= 0 ? m_ : 1);
                    const Shown f = fuse(v, exponent, only, true, t, pt, ray.view);
                    if (f.alpha > 0.0) accumulate(f.colour, f.alpha, f.classified, t, out, depth);
                    return out->a < p_.earlyTermination;
                });
    }

    // Pre-integrated classification of the one volume's sample at t (value v, point pt): the
    // segment to the next plane — the one that leaves the volume stops at the exit face, at
    // this sample's value; the first sample also takes the part from the entry face to it.
    void segment(const PixelRay& ray, double t, const glm::dvec3& pt, double v, glm::dvec4* out,
                 float* depth) const {
        const ReferenceLayer& l = layer(0);
        const double ds = p_.sampleDistance;
        double vb = v, vm = v, span = 1.0;
        const double next = l.field(ray.a + (t + ds) * ray.b);
        if (t + ds > ray.t1) {
            span = std::clamp((ray.t1 - t) / ds, 0.0, 1.0);
        } else if (std::isfinite(next)) {
            vb = next;
            // The midpoint only where the second difference allows a curved segment (more
            // than 4 table bins; a quadratic's midpoint is off its chord by d2/8).
            vm = 0.5 * (v + vb);
            const double bin = (l.tf.rangeMax() - l.tf.rangeMin()) / 255.0;
            const double behind = l.field(ray.a + (t - ds) * ray.b);
            if (!(std::abs(vb - 2.0 * v + behind) <= 4.0 * bin)) {
                const double mid = l.field(ray.a + (t + 0.5 * ds) * ray.b);
                if (std::isfinite(mid)) vm = mid;
            }
        }
        if (t - ds < ray.t0) {
            const double part = std::clamp((t - ray.t0) / ds, 0.0, 1.0);
            Shown s;
            if (integrateSegment(v, v, v, part, ray.stepScale, &s) &&
                styleSegment(ray.a + (t - part * ds) * ray.b, pt, t, ray.view, &s))
                accumulate(s.colour, s.alpha, s.classified, t, out, depth);
        }
        Shown s;
        if (integrateSegment(v, vm, vb, span, ray.stepScale, &s) &&
            styleSegment(pt, ray.a + (t + span * ds) * ray.b, t, ray.view, &s))
            accumulate(s.colour, s.alpha, s.classified, t, out, depth);
    }

    // Pre-integration, directly (not from a table): the segment's value runs linearly from v to
    // vb, or — where the value halfway, vm, departs from that chord by more than a table bin
    // (1/255 of the transfer function's range) — linearly through vm in two halves; 256
    // sub-segments front to back over `span` of the step. False when it shows nothing.
    bool integrateSegment(double v, double vm, double vb, double span, double stepScale,
                          Shown* out) const {
        const ReferenceLayer& l = layer(0);
        const double bin = (l.tf.rangeMax() - l.tf.rangeMin()) / 255.0;
        const bool curved = std::abs(vm - 0.5 * (v + vb)) > bin;
        constexpr int kSubs = 256;
        const double subExponent = p_.sampleDistance / (kSubs * p_.opacityUnitDistance);
        glm::dvec3 cs(0.0);
        double as = 0.0;
        for (int m = 0; m < kSubs; ++m) {
            const double x = (m + 0.5) / kSubs;  // position along the segment
            const double s = !curved   ? v + x * (vb - v)
                             : x < 0.5 ? v + 2.0 * x * (vm - v)
                                       : vm + (2.0 * x - 1.0) * (vb - vm);
            const glm::vec4 c = l.tf.lookup(s);
            if (!(c.a > 0.0f)) continue;
            const double am = 1.0 - std::pow(1.0 - double(c.a), subExponent);
            cs += (1.0 - as) * am * glm::dvec3(c);
            as += (1.0 - as) * am;
        }
        if (!(as > 0.0)) return false;
        out->colour = cs / as;
        out->classified = as;
        // The integral is over a segment of Δs; this one is Δs·stepScale·span long.
        out->alpha = stepOpacity(l.style, as, stepScale * span);
        return true;
    }

    // The gradient's styles of a segment from `front` to `back` (view depth t): Simpson's rule
    // over its front, middle and back, each point's colour weighted by its gradient opacity;
    // then depth cueing. False when nothing is left to show.
    bool styleSegment(const glm::dvec3& front, const glm::dvec3& back, double t,
                      const glm::dvec3& view, Shown* s) const {
        const ReferenceLayer& l = layer(0);
        const glm::dvec3 points[3] = {front, 0.5 * (front + back), back};
        const double weights[3] = {1.0, 4.0, 1.0};
        glm::dvec3 sum(0.0);
        double factor = 0.0;
        for (int i = 0; i < 3; ++i) {
            const glm::dvec4 st = styledPoint(l, s->colour, points[i], view);
            sum += weights[i] * st.a * glm::dvec3(st);
            factor += weights[i] * st.a;
        }
        if (!(factor > 0.0)) return false;
        s->colour = sum / factor;
        s->alpha *= factor / 6.0;
        if (l.style.depthCue.enabled) depthCue(l.style.depthCue, t, &s->colour, &s->alpha);
        return s->alpha > 0.0;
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
        const Shown f = fuse(value, 1.0, -1, false, 0.0, glm::dvec3(0.0), ray.view);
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

Image renderReference(const ReferenceParams& p, const std::vector<ReferenceLayer>& layers,
                      Fusion fusion) {
    KDSWAP_CHECK(p.width > 0 && p.height > 0);
    KDSWAP_CHECK(p.sampleDistance > 0.0);
    KDSWAP_CHECK(p.opacityUnitDistance > 0.0);
    const Renderer renderer(p, layers, fusion);
    Image image(p.width, p.height, p.withDepth);
    for (int py = 0; py < p.height; ++py)
        for (int px = 0; px < p.width; ++px) renderer.render(px, py, image);
    return image;
}

Image renderReference(const ReferenceParams& params, const TransferFunction& tf,
                      const ScalarField& field, const Box3d& worldBox,
                      const GradientOpacity* gradientOpacity) {
    ReferenceLayer layer;
    layer.field = field;
    layer.worldBox = worldBox;
    layer.tf = tf;
    layer.style = params.style;
    layer.gradientEpsilon = params.gradientEpsilon;
    layer.gradientOpacity = gradientOpacity;
    return renderReference(params, {layer}, Fusion::Intermix);
}

}  // namespace kdswap
