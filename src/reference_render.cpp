// CPU reference volume renderer: per pixel, the global sample planes that cut the ray inside
// the box and the kept region, sampled, classified, shaded and composited as docs/styles.md
// defines, in double precision. Nothing here is shared with the GPU shaders.
#include "src/reference_render.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "src/log.h"
#include "src/reference_ray.h"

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

using namespace reference;  // the ray geometry (src/reference_ray.h)

// The shading context of one ray.
struct Ray {
    glm::dvec3 view;   // V: towards the eye
    glm::dvec3 light;  // L: towards the light
    glm::dvec3 half;   // H = normalize(L + V)
};

// Lit colour of straight colour `c` with unit normal `n` (valid when `hasNormal`), per
// docs/styles.md: two-sided (n faces the viewer), Blinn–Phong or Gooch, clamped to [0, 1].
glm::dvec3 shade(const VolumeStyle& style, Shading shading, const glm::dvec3& c, bool hasNormal,
                 glm::dvec3 n, const Ray& ray) {
    if (shading == Shading::None) return c;
    const Lighting& l = style.lighting;
    double nl = 1.0, nh = 0.0;
    if (hasNormal) {
        if (glm::dot(n, ray.view) < 0.0) n = -n;
        nl = glm::dot(n, ray.light);
        nh = std::max(glm::dot(n, ray.half), 0.0);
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

// Shading and silhouettes of straight colour c with gradient g (no normal at or below
// epsilon).
glm::dvec3 styledColour(const VolumeStyle& st, const glm::dvec3& c, const glm::dvec3& g,
                        double epsilon, const Ray& ray) {
    const double gm = glm::length(g);
    const bool hasNormal = gm > epsilon;
    const glm::dvec3 n = hasNormal ? -g / gm : glm::dvec3(0.0);
    glm::dvec3 colour = shade(st, st.shading, c, hasNormal, n, ray);
    if (st.silhouettes.enabled && hasNormal) {
        const Silhouettes& s = st.silhouettes;
        const double e = std::clamp(
            s.sharpness * (1.0 - std::abs(glm::dot(n, ray.view)) / s.threshold), 0.0, 1.0);
        const double m = std::clamp(2.0 * gm / s.gradient - 1.0, 0.0, 1.0);
        colour = glm::mix(colour, glm::dvec3(s.colour), e * m);
    }
    return colour;
}

class PixelRenderer {
  public:
    PixelRenderer(const ReferenceParams& p, const TransferFunction& tf, const ScalarField& field,
                  const Box3d& box, const GradientOpacity* go)
        : p_(p), tf_(tf), field_(field), box_(box), go_(go) {
        frame_ = cameraFrame(p.camera, static_cast<double>(p.width) / p.height);
        if (p.style.gradientOpacity) KDSWAP_CHECK(go != nullptr);
        isoShading_ = p.style.shading == Shading::None ? Shading::Phong : p.style.shading;
    }

    void render(int px, int py, Image& image) const {
        const glm::dvec2 ndc = pixelNdc(px, py, p_.width, p_.height);
        // p(t) = a + t·b, affine in the view depth for both projections.
        const glm::dvec3 a = frame_.pointAt(ndc, 0.0);
        const glm::dvec3 b = frame_.pointAt(ndc, 1.0) - a;
        double t0, t1;
        clipRay(box_, a, b, &t0, &t1);
        if (!frame_.orthographic) t0 = std::max(t0, 0.0);
        if (!(t0 <= t1)) return;
        Ray ray;
        ray.view = -glm::normalize(b);
        const Lighting& l = p_.style.lighting;
        // A headlight sits at the eye (VTK's): towards it is the view direction of the ray.
        ray.light = l.headlight ? ray.view : glm::normalize(glm::dvec3(l.direction));
        ray.half = glm::normalize(ray.light + ray.view);
        const double ds = p_.sampleDistance;
        // One plane beyond each end: the inside test below is the arbiter.
        const long long k0 = static_cast<long long>(std::ceil(t0 / ds)) - 1;
        const long long k1 = static_cast<long long>(std::floor(t1 / ds)) + 1;
        const double stepScale = frame_.stepScale(ndc);
        glm::dvec4 out(0.0);
        float depth = kNoDepth;
        if (p_.style.projection == Projection::Composite)
            composite(a, b, t0, t1, k0, k1, stepScale, ray, &out, &depth);
        else
            project(a, b, k0, k1, &out, &depth);
        image.at(px, py) = glm::vec4(out);
        if (p_.withDepth) image.depthAt(px, py) = depth;
    }

  private:
    // Where sample t of the ray counts, and the field there (NaN when it does not).
    double valueAt(const glm::dvec3& a, const glm::dvec3& b, double t) const {
        if (!frame_.orthographic && t <= 0.0) return std::nan("");
        const glm::dvec3 pt = a + t * b;
        if (!insideClosed(box_, pt) || !kept(p_.clip, pt)) return std::nan("");
        const double v = field_(pt);
        return std::isfinite(v) ? v : std::nan("");
    }

    // Central differences, world units (a non-finite neighbour gives no gradient).
    glm::dvec3 gradient(const glm::dvec3& pt) const {
        glm::dvec3 g(0.0);
        for (int axis = 0; axis < 3; ++axis) {
            glm::dvec3 h(0.0);
            h[axis] = p_.gradientStep[axis];
            const double d = field_(pt + h) - field_(pt - h);
            if (!std::isfinite(d)) return glm::dvec3(0.0);
            g[axis] = d / (2.0 * p_.gradientStep[axis]);
        }
        return g;
    }

    void accumulate(const glm::dvec3& colour, double alpha, double classified, double t,
                    glm::dvec4* out, float* depth) const {
        if (p_.withDepth && *depth == kNoDepth && classified >= p_.depthThreshold && alpha > 0.0)
            *depth = static_cast<float>(t);
        *out += (1.0 - out->a) * glm::dvec4(colour * alpha, alpha);
    }

    // The lit colour of an isosurface crossing or a cap.
    glm::dvec3 litSurface(const glm::dvec3& c, const glm::dvec3& normal, const Ray& ray,
                          Shading shading) const {
        const double len = glm::length(normal);
        return shade(p_.style, shading, c, len > 0.0, len > 0.0 ? normal / len : normal, ray);
    }

    // The cap where the ray enters the kept region through a clip surface inside the volume.
    void cap(const glm::dvec3& a, const glm::dvec3& b, double t0, double t1, const Ray& ray,
             glm::dvec4* out, float* depth) const {
        const KeptInterval k = keptInterval(p_.clip, a, b);
        const bool entersInside =
            k.in > t0 && k.in <= t1 && k.in <= k.out && (frame_.orthographic || k.in > 0.0);
        if (entersInside) {
            const double v = field_(a + k.in * b);
            if (std::isfinite(v)) {
                const glm::vec4 c = tf_.lookup(v);
                const double alpha = std::min(1.0, double(c.a) * p_.clip.capGain);
                if (alpha > 0.0) {
                    const glm::dvec3 col =
                        litSurface(glm::dvec3(c), k.entryNormal, ray, p_.style.shading);
                    accumulate(col, alpha, alpha, k.in, out, depth);
                }
            }
        }
    }

    // The isosurfaces the ray crosses between (prevT, prevV) and (t, v), composited nearest
    // first (bisection on the field itself, to double precision).
    void crossings(const glm::dvec3& a, const glm::dvec3& b, double prevV, double prevT, double v,
                   double t, const Ray& ray, glm::dvec4* out, float* depth) const {
        const VolumeStyle& st = p_.style;
        const double ert = p_.earlyTermination;
        struct Hit {
            double t;
            int iso;
        };
        Hit hits[kMaxIsosurfaces];
        int n = 0;
        for (int i = 0; i < st.isoCount; ++i) {
            const double w = st.iso[i].value;
            if ((prevV < w) == (v < w)) continue;
            // Bisection on the field itself, to double precision.
            double lo = prevT, hi = t;
            const bool loBelow = prevV < w;
            for (int it = 0; it < 60; ++it) {
                const double mid = 0.5 * (lo + hi);
                const double fm = field_(a + mid * b);
                if ((fm < w) == loBelow)
                    lo = mid;
                else
                    hi = mid;
            }
            const double th = 0.5 * (lo + hi);
            if (!kept(p_.clip, a + th * b)) continue;
            // Insertion by depth.
            int j = n++;
            for (; j > 0 && hits[j - 1].t > th; --j) hits[j] = hits[j - 1];
            hits[j] = {th, i};
        }
        for (int h = 0; h < n && out->a < ert; ++h) {
            const Isosurface& iso = st.iso[hits[h].iso];
            const glm::dvec3 ph = a + hits[h].t * b;
            const glm::dvec3 col =
                litSurface(glm::dvec3(iso.rgba), -gradient(ph), ray, isoShading_);
            accumulate(col, iso.rgba.a, iso.rgba.a, hits[h].t, out, depth);
        }
    }

    void composite(const glm::dvec3& a, const glm::dvec3& b, double t0, double t1, long long k0,
                   long long k1, double stepScale, const Ray& ray, glm::dvec4* out,
                   float* depth) const {
        const VolumeStyle& st = p_.style;
        const double ds = p_.sampleDistance;
        const double exponent = ds * stepScale / p_.opacityUnitDistance;
        const double ert = p_.earlyTermination;

        if (p_.clip.active() && p_.clip.capping) cap(a, b, t0, t1, ray, out, depth);

        double prevV = std::nan(""), prevT = 0.0;
        for (long long k = k0; k <= k1 && out->a < ert; ++k) {
            const double t = static_cast<double>(k) * ds;
            const double v = valueAt(a, b, t);
            if (std::isnan(v)) {
                prevV = v;
                continue;
            }
            const glm::dvec3 pt = a + t * b;
            // Isosurfaces crossed since the previous sample, nearest first.
            if (st.isoCount > 0 && !std::isnan(prevV)) {
                crossings(a, b, prevV, prevT, v, t, ray, out, depth);
                if (!(out->a < ert)) break;
            }
            prevV = v, prevT = t;

            // Classification: straight colour and the step's opacity, then the styles.
            glm::dvec3 colour;
            double alpha, classified;
            glm::dvec3 back = pt;  // the segment's back end (post: the sample itself)
            if (p_.classification == Classification::Post) {
                const glm::vec4 c = tf_.lookup(v);
                if (!(c.a > 0.0f)) continue;
                colour = glm::dvec3(c);
                classified = c.a;
                alpha = referenceStepOpacity(p_.style, c.a, exponent);
            } else {
                // The segment to the next plane. The one that leaves the volume stops at the
                // exit face (at this sample's value); the first sample also takes the part from
                // the entry face to it.
                const glm::dvec3 next = a + (t + ds) * b;
                double vb = v, vm = v, span = 1.0;
                if (t + ds > t1) {
                    span = std::clamp((t1 - t) / ds, 0.0, 1.0);
                } else if (std::isfinite(field_(next))) {
                    vb = field_(next);
                    // The midpoint only where the second difference allows a curved segment
                    // (more than 4 table bins; a quadratic's midpoint is off its chord by d2/8).
                    vm = 0.5 * (v + vb);
                    const double bin = (tf_.rangeMax() - tf_.rangeMin()) / 255.0;
                    const double behind = field_(a + (t - ds) * b);
                    if (!(std::abs(vb - 2.0 * v + behind) <= 4.0 * bin)) {
                        const double mid = field_(a + (t + 0.5 * ds) * b);
                        if (std::isfinite(mid)) vm = mid;
                    }
                }
                if (t - ds < t0) {
                    glm::dvec3 c0;
                    double a0, cls0;
                    const double part = std::clamp((t - t0) / ds, 0.0, 1.0);
                    if (integrateSegment(v, v, v, part, stepScale, &c0, &a0, &cls0) &&
                        styleSample(a + (t - part * ds) * b, pt, t, ray, &c0, &a0))
                        accumulate(c0, a0, cls0, t, out, depth);
                }
                if (!integrateSegment(v, vm, vb, span, stepScale, &colour, &alpha, &classified))
                    continue;
                back = a + (t + span * ds) * b;
            }
            if (styleSample(pt, back, t, ray, &colour, &alpha))
                accumulate(colour, alpha, classified, t, out, depth);
        }
    }

    // Pre-integration, directly (not from a table): the segment's value runs linearly from v to
    // vb, or — where the value halfway, vm, departs from that chord by more than a table bin
    // (1/255 of the transfer function's range) — linearly through vm in two halves; 256
    // sub-segments front to back over `span` of the step. False when it shows nothing.
    bool integrateSegment(double v, double vm, double vb, double span, double stepScale,
                          glm::dvec3* colour, double* alpha, double* classified) const {
        const double bin = (tf_.rangeMax() - tf_.rangeMin()) / 255.0;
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
            const glm::vec4 c = tf_.lookup(s);
            if (!(c.a > 0.0f)) continue;
            const double am = 1.0 - std::pow(1.0 - double(c.a), subExponent);
            cs += (1.0 - as) * am * glm::dvec3(c);
            as += (1.0 - as) * am;
        }
        if (!(as > 0.0)) return false;
        *colour = cs / as;
        *classified = as;
        // The integral is over a segment of Δs; this one is Δs·stepScale·span long.
        *alpha = referenceStepOpacity(p_.style, as, stepScale * span);
        return true;
    }

    // The gradient's styles at one point for straight colour c: rgb shaded and silhouetted, a
    // the gradient-opacity factor (1 without).
    glm::dvec4 styledPoint(const glm::dvec3& c, const glm::dvec3& pt, const Ray& ray) const {
        const VolumeStyle& st = p_.style;
        const glm::dvec3 g = gradient(pt);
        const double factor = st.gradientOpacity ? double(go_->lookup(glm::length(g))) : 1.0;
        return glm::dvec4(styledColour(st, c, g, p_.gradientEpsilon, ray), factor);
    }

    // Gradient opacity, shading, silhouettes and depth cueing of the sample at view depth t
    // whose segment runs from `front` to `back`: post-classified, the point itself (front ==
    // back); pre-integrated, Simpson's rule over the segment's front, middle and back, each
    // point's colour weighted by its gradient opacity. False when nothing is left to show.
    bool styleSample(const glm::dvec3& front, const glm::dvec3& back, double t, const Ray& ray,
                     glm::dvec3* colour, double* alpha) const {
        const VolumeStyle& st = p_.style;
        if (st.needsGradient()) {
            if (p_.classification == Classification::Post) {
                const glm::dvec4 s = styledPoint(*colour, front, ray);
                *colour = glm::dvec3(s);
                *alpha *= s.a;
            } else {
                const glm::dvec3 points[3] = {front, 0.5 * (front + back), back};
                const double weights[3] = {1.0, 4.0, 1.0};
                glm::dvec3 sum(0.0);
                double factor = 0.0;
                for (int i = 0; i < 3; ++i) {
                    const glm::dvec4 s = styledPoint(*colour, points[i], ray);
                    sum += weights[i] * s.a * glm::dvec3(s);
                    factor += weights[i] * s.a;
                }
                if (!(factor > 0.0)) return false;
                *colour = sum / factor;
                *alpha *= factor / 6.0;
            }
            if (!(*alpha > 0.0)) return false;
        }
        if (st.depthCue.enabled) referenceDepthCue(st.depthCue, t, colour, alpha);
        return *alpha > 0.0;
    }

    // MIP, MinIP, average: the value along the ray, then classified once.
    void project(const glm::dvec3& a, const glm::dvec3& b, long long k0, long long k1,
                 glm::dvec4* out, float* depth) const {
        const Projection proj = p_.style.projection;
        double acc = proj == Projection::Mip ? -kInf : proj == Projection::Minip ? kInf : 0.0;
        long long count = 0;
        for (long long k = k0; k <= k1; ++k) {
            const double t = static_cast<double>(k) * p_.sampleDistance;
            const double v = valueAt(a, b, t);
            if (std::isnan(v)) continue;
            ++count;
            if (proj == Projection::Mip)
                acc = std::max(acc, v);
            else if (proj == Projection::Minip)
                acc = std::min(acc, v);
            else
                acc += v;
            if (p_.withDepth && *depth == kNoDepth && tf_.lookup(v).a >= p_.depthThreshold)
                *depth = static_cast<float>(t);
        }
        if (count == 0) return;
        if (proj == Projection::Average) acc /= static_cast<double>(count);
        const glm::vec4 c = tf_.lookup(acc);
        *out = glm::dvec4(glm::dvec3(c) * double(c.a), c.a);
    }

    const ReferenceParams& p_;
    const TransferFunction& tf_;
    const ScalarField& field_;
    Box3d box_;
    const GradientOpacity* go_;
    CameraFrame frame_;
    Shading isoShading_ = Shading::Phong;
};

}  // namespace

glm::dvec3 referenceStyled(const VolumeStyle& style, const glm::dvec3& c, const glm::dvec3& g,
                           double epsilon, const glm::dvec3& view) {
    Ray ray;
    ray.view = view;
    ray.light =
        style.lighting.headlight ? view : glm::normalize(glm::dvec3(style.lighting.direction));
    ray.half = glm::normalize(ray.light + ray.view);
    return styledColour(style, c, g, epsilon, ray);
}

double referenceStepOpacity(const VolumeStyle& style, double alpha, double exponent) {
    return 1.0 - std::pow(1.0 - alpha, exponent * double(style.density));
}

void referenceDepthCue(const DepthCue& dc, double t, glm::dvec3* colour, double* alpha) {
    const double d = std::clamp((t - dc.near) / (dc.far - dc.near), 0.0, 1.0);
    const glm::dvec3 tint = glm::mix(glm::dvec3(dc.nearColour), glm::dvec3(dc.farColour), d);
    *colour *= glm::mix(glm::dvec3(1.0), tint, double(dc.strength));
    *alpha *= 1.0 - dc.strength * d;
}

Image renderReference(const ReferenceParams& params, const TransferFunction& tf,
                      const ScalarField& field, const Box3d& worldBox,
                      const GradientOpacity* gradientOpacity) {
    KDSWAP_CHECK(params.width > 0 && params.height > 0);
    KDSWAP_CHECK(params.sampleDistance > 0.0);
    KDSWAP_CHECK(params.opacityUnitDistance > 0.0);
    const PixelRenderer renderer(params, tf, field, worldBox, gradientOpacity);
    Image image(params.width, params.height, params.withDepth);
    for (int py = 0; py < params.height; ++py)
        for (int px = 0; px < params.width; ++px) renderer.render(px, py, image);
    return image;
}

}  // namespace kdswap
