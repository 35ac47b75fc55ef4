// CPU reference volume renderer: per pixel, the global sample planes that cut the ray inside
// the box and the kept region, sampled, classified, shaded and composited as docs/styles.md
// defines, in double precision. Nothing here is shared with the GPU shaders.
#include "src/reference_render.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "src/log.h"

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
    r.gradientEpsilon = params.gradientEpsilon;
    r.gradientStep = gradientStep;
    r.style = params.style;
    r.clip = params.clip;
    return r;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool insideClosed(const Box3d& box, const glm::dvec3& p) {
    return p.x >= box.lo.x && p.y >= box.lo.y && p.z >= box.lo.z && p.x <= box.hi.x &&
           p.y <= box.hi.y && p.z <= box.hi.z;
}

// The interval [t0, t1] where p(t) = a + t·b lies in the box (slab method), empty when
// t0 > t1; `entryNormal` is the outward normal of the face the ray enters through.
void clipRay(const Box3d& box, const glm::dvec3& a, const glm::dvec3& b, double* t0, double* t1,
             glm::dvec3* entryNormal = nullptr) {
    double lo = -kInf, hi = kInf;
    glm::dvec3 normal(0.0);
    for (int axis = 0; axis < 3; ++axis) {
        if (b[axis] == 0.0) {
            if (a[axis] < box.lo[axis] || a[axis] > box.hi[axis]) {
                *t0 = 1.0;
                *t1 = 0.0;
                return;
            }
            continue;
        }
        double ta = (box.lo[axis] - a[axis]) / b[axis];
        double tb = (box.hi[axis] - a[axis]) / b[axis];
        glm::dvec3 n(0.0);
        n[axis] = b[axis] > 0.0 ? -1.0 : 1.0;  // the face met first faces the ray
        if (ta > tb) std::swap(ta, tb);
        if (ta > lo) lo = ta, normal = n;
        hi = std::min(hi, tb);
    }
    *t0 = lo;
    *t1 = hi;
    if (entryNormal) *entryNormal = normal;
}

// The kept region of the clipping along a ray: [in, out], with the outward normal of the
// surface entered at `in` (zero when the ray starts inside every plane and the box).
struct KeptInterval {
    double in = -kInf, out = kInf;
    glm::dvec3 entryNormal{0.0};
};

KeptInterval keptInterval(const Clipping& clip, const glm::dvec3& a, const glm::dvec3& b) {
    KeptInterval k;
    for (int i = 0; i < clip.planeCount; ++i) {
        const ClipPlane& pl = clip.planes[i];
        // (a + t·b − o)·n ≥ 0  ⇔  d0 + t·d1 ≥ 0.
        const double d0 = glm::dot(a - pl.point, pl.normal), d1 = glm::dot(b, pl.normal);
        if (d1 == 0.0) {
            if (d0 < 0.0) k.in = kInf, k.out = -kInf;
            continue;
        }
        const double t = -d0 / d1;
        if (d1 > 0.0) {
            if (t > k.in) k.in = t, k.entryNormal = -pl.normal;
        } else {
            k.out = std::min(k.out, t);
        }
    }
    if (clip.box) {
        double t0, t1;
        glm::dvec3 n;
        clipRay(clip.boxWorld, a, b, &t0, &t1, &n);
        if (t0 > k.in) k.in = t0, k.entryNormal = n;
        k.out = std::min(k.out, t1);
    }
    return k;
}

bool kept(const Clipping& clip, const glm::dvec3& p) {
    for (int i = 0; i < clip.planeCount; ++i)
        if (glm::dot(p - clip.planes[i].point, clip.planes[i].normal) < 0.0) return false;
    return !clip.box || insideClosed(clip.boxWorld, p);
}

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

    void composite(const glm::dvec3& a, const glm::dvec3& b, double t0, double t1, long long k0,
                   long long k1, double stepScale, const Ray& ray, glm::dvec4* out,
                   float* depth) const {
        const VolumeStyle& st = p_.style;
        const double ds = p_.sampleDistance;
        const double exponent = ds * stepScale / p_.opacityUnitDistance;
        const double ert = p_.earlyTermination;

        // The cap where the ray enters the kept region through a clip surface inside the volume.
        if (p_.clip.active() && p_.clip.capping) {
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
                            litSurface(glm::dvec3(c), k.entryNormal, ray, st.shading);
                        accumulate(col, alpha, alpha, k.in, out, depth);
                    }
                }
            }
        }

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
                alpha = 1.0 - std::pow(1.0 - double(c.a), exponent);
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
        *alpha = 1.0 - std::pow(1.0 - as, stepScale * span);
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

Image renderReferenceFused(const ReferenceParams& p, const std::vector<ReferenceLayer>& layers,
                           Fusion fusion) {
    KDSWAP_CHECK(!layers.empty());
    const int m = static_cast<int>(layers.size());
    Box3d box = layers[0].worldBox;
    for (const ReferenceLayer& l : layers) {
        box.lo = glm::min(box.lo, l.worldBox.lo);
        box.hi = glm::max(box.hi, l.worldBox.hi);
    }
    const CameraFrame frame = cameraFrame(p.camera, static_cast<double>(p.width) / p.height);
    Image image(p.width, p.height, p.withDepth);
    const double ds = p.sampleDistance;
    const Projection projection = layers[0].style.projection;
    // The field, its gradient (a label map's: of its region) at a point, per layer.
    const auto valueOf = [&](const ReferenceLayer& l, const glm::dvec3& pt) {
        return insideClosed(l.worldBox, pt) ? l.field(pt) : std::nan("");
    };
    const auto gradientOf = [&](const ReferenceLayer& l, const glm::dvec3& pt) {
        glm::dvec3 g(0.0);
        for (int axis = 0; axis < 3; ++axis) {
            glm::dvec3 h(0.0);
            h[axis] = p.gradientStep[axis];
            double f1 = l.field(pt + h), f0 = l.field(pt - h);
            if (l.label) f1 = f1 != 0.0 && std::isfinite(f1), f0 = f0 != 0.0 && std::isfinite(f0);
            if (!std::isfinite(f1 - f0)) return glm::dvec3(0.0);
            g[axis] = (f1 - f0) / (2.0 * p.gradientStep[axis]);
        }
        return g;
    };
    for (int py = 0; py < p.height; ++py)
        for (int px = 0; px < p.width; ++px) {
            const glm::dvec2 ndc = pixelNdc(px, py, p.width, p.height);
            const glm::dvec3 a = frame.pointAt(ndc, 0.0);
            const glm::dvec3 b = frame.pointAt(ndc, 1.0) - a;
            double t0, t1;
            clipRay(box, a, b, &t0, &t1);
            if (!frame.orthographic) t0 = std::max(t0, 0.0);
            if (!(t0 <= t1)) continue;
            const glm::dvec3 view = -glm::normalize(b);
            const double stepScale = frame.stepScale(ndc);
            glm::dvec4 out(0.0);
            float depth = kNoDepth;
            const long long k0 = static_cast<long long>(std::ceil(t0 / ds)) - 1;
            const long long k1 = static_cast<long long>(std::floor(t1 / ds)) + 1;
            // The fused classification of values v (one a layer, NaN: none there) with opacity
            // exponent `exponent`, of layer `only` alone when ≥ 0, styled at point pt (view
            // depth t) or not: straight colour, opacity, the largest classified opacity.
            const auto fuse = [&](const std::vector<double>& v, double exponent, int only,
                                  bool styled, double t, const glm::dvec3& pt,
                                  glm::dvec3* colourOut, double* alphaOut, double* classifiedOut) {
                glm::dvec3 sumC(0.0), bestC(0.0);
                double sumA = 0.0, transmit = 1.0, best = 0.0, bestAlpha = 0.0, classified = 0.0;
                for (int i = 0; i < m; ++i) {
                    const ReferenceLayer& l = layers[static_cast<std::size_t>(i)];
                    const double vi = v[static_cast<std::size_t>(i)];
                    if ((only >= 0 && i != only) || !l.visible || !std::isfinite(vi)) continue;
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
                    if (!(e.a > 0.0)) continue;
                    glm::dvec3 colour(e);
                    if (styled && (l.style.shading != Shading::None ||
                                   l.style.silhouettes.enabled || l.style.gradientOpacity)) {
                        const glm::dvec3 g = gradientOf(l, pt);
                        if (l.style.gradientOpacity)
                            e.a *= double(l.gradientOpacity->lookup(glm::length(g)));
                        colour = referenceStyled(l.style, colour, g, l.gradientEpsilon, view);
                    }
                    double alpha = 1.0 - std::pow(1.0 - e.a, exponent);
                    if (styled && l.style.depthCue.enabled)
                        referenceDepthCue(l.style.depthCue, t, &colour, &alpha);
                    if (fusion == Fusion::Channels) {
                        glm::dvec3 channel(0.0);
                        channel[i] = 1.0;
                        colour = channel * std::max({colour.r, colour.g, colour.b});
                    }
                    if (fusion == Fusion::Priority) {
                        if (e.a > best) best = e.a, bestC = colour, bestAlpha = alpha;
                        continue;
                    }
                    sumC += alpha * colour;
                    sumA += alpha;
                    transmit *= 1.0 - alpha;
                    classified = std::max(classified, e.a);
                }
                *colourOut = sumA > 0.0 ? sumC / sumA : glm::dvec3(0.0);
                *alphaOut = 1.0 - transmit;
                *classifiedOut = classified;
                if (fusion == Fusion::Priority)
                    *colourOut = bestC, *alphaOut = bestAlpha, *classifiedOut = best;
            };
            // The samples of the ray in the scene's box: each point's layer values.
            const auto samples = [&](auto&& visit) {
                for (long long k = k0; k <= k1; ++k) {
                    const double t = static_cast<double>(k) * ds;
                    const glm::dvec3 pt = a + t * b;
                    if ((!frame.orthographic && t <= 0.0) || !insideClosed(box, pt) ||
                        !kept(p.clip, pt))
                        continue;
                    std::vector<double> v(static_cast<std::size_t>(m));
                    for (int i = 0; i < m; ++i)
                        v[static_cast<std::size_t>(i)] =
                            valueOf(layers[static_cast<std::size_t>(i)], pt);
                    if (!visit(k, t, pt, v)) break;
                }
            };
            if (projection == Projection::Composite) {
                // The previous sample (k − 1 when it was in the box and kept), for the
                // isosurfaces crossed since.
                std::vector<double> prev;
                long long prevK = 0;
                samples([&](long long k, double t, const glm::dvec3& pt,
                            const std::vector<double>& v) {
                    if (!prev.empty() && prevK == k - 1) {
                        // Every visible layer's isosurfaces crossed since, nearest first:
                        // bisection on its field, lit by its shading (none: Phong).
                        std::vector<std::pair<double, glm::dvec4>> hits;
                        for (int i = 0; i < m; ++i) {
                            const ReferenceLayer& l = layers[static_cast<std::size_t>(i)];
                            const double v0 = prev[static_cast<std::size_t>(i)];
                            const double v1 = v[static_cast<std::size_t>(i)];
                            if (!l.visible || !std::isfinite(v0) || !std::isfinite(v1)) continue;
                            for (int j = 0; j < l.style.isoCount; ++j) {
                                const double w = l.style.iso[j].value;
                                if ((v0 < w) == (v1 < w)) continue;
                                double lo = t - ds, hi = t;
                                for (int it = 0; it < 60; ++it) {
                                    const double mid = 0.5 * (lo + hi);
                                    if ((l.field(a + mid * b) < w) == (v0 < w))
                                        lo = mid;
                                    else
                                        hi = mid;
                                }
                                const double th = 0.5 * (lo + hi);
                                if (!kept(p.clip, a + th * b)) continue;
                                VolumeStyle surface = l.style;
                                if (surface.shading == Shading::None)
                                    surface.shading = Shading::Phong;
                                surface.silhouettes.enabled = false;
                                const glm::dvec4 c(l.style.iso[j].rgba);
                                hits.emplace_back(
                                    th, glm::dvec4(
                                            referenceStyled(surface, glm::dvec3(c),
                                                            gradientOf(l, a + th * b), 0.0, view),
                                            c.a));
                            }
                        }
                        std::sort(hits.begin(), hits.end(),
                                  [](const auto& x, const auto& y) { return x.first < y.first; });
                        for (const auto& [th, c] : hits) {
                            if (p.withDepth && depth == kNoDepth && c.a >= p.depthThreshold)
                                depth = static_cast<float>(th);
                            out += (1.0 - out.a) * glm::dvec4(glm::dvec3(c) * c.a, c.a);
                        }
                    }
                    prev = v;
                    prevK = k;
                    if (!(out.a < p.earlyTermination)) return false;
                    // Alternating sampling: sample k is volume k mod M's, with the opacity of
                    // M steps.
                    const int only =
                        fusion == Fusion::Alternate ? static_cast<int>(((k % m) + m) % m) : -1;
                    const double exponent =
                        ds * stepScale / p.opacityUnitDistance * (only >= 0 ? m : 1);
                    glm::dvec3 colour;
                    double alpha, classified;
                    fuse(v, exponent, only, true, t, pt, &colour, &alpha, &classified);
                    if (alpha > 0.0) {
                        if (p.withDepth && depth == kNoDepth && classified >= p.depthThreshold)
                            depth = static_cast<float>(t);
                        out += (1.0 - out.a) * glm::dvec4(colour * alpha, alpha);
                    }
                    return out.a < p.earlyTermination;
                });
            } else {
                // Each visible layer's values projected over the samples where some visible
                // layer has one (the average divides each sum by their count), then fused as
                // one unstyled sample whose opacities are the classified ones.
                const double init = projection == Projection::Mip     ? -kInf
                                    : projection == Projection::Minip ? kInf
                                                                      : 0.0;
                std::vector<double> acc(static_cast<std::size_t>(m), init);
                std::vector<bool> seen(static_cast<std::size_t>(m), false);
                long long count = 0;
                samples(
                    [&](long long, double t, const glm::dvec3& pt, const std::vector<double>& v) {
                        bool any = false;
                        for (int i = 0; i < m; ++i) {
                            const double vi = v[static_cast<std::size_t>(i)];
                            if (!layers[static_cast<std::size_t>(i)].visible || std::isnan(vi))
                                continue;
                            any = true;
                            double& ai = acc[static_cast<std::size_t>(i)];
                            seen[static_cast<std::size_t>(i)] = true;
                            ai = projection == Projection::Mip     ? std::max(ai, vi)
                                 : projection == Projection::Minip ? std::min(ai, vi)
                                                                   : ai + vi;
                        }
                        if (!any) return true;
                        ++count;
                        if (p.withDepth && depth == kNoDepth) {
                            glm::dvec3 colour;
                            double alpha, classified;
                            fuse(v, 1.0, -1, false, t, pt, &colour, &alpha, &classified);
                            if (classified >= p.depthThreshold) depth = static_cast<float>(t);
                        }
                        return true;
                    });
                if (count > 0) {
                    std::vector<double> value(static_cast<std::size_t>(m), std::nan(""));
                    for (std::size_t i = 0; i < value.size(); ++i)
                        if (projection == Projection::Average)
                            value[i] = acc[i] / static_cast<double>(count);
                        else if (seen[i])
                            value[i] = acc[i];
                    glm::dvec3 colour;
                    double alpha, classified;
                    fuse(value, 1.0, -1, false, 0.0, glm::dvec3(0.0), &colour, &alpha, &classified);
                    out = glm::dvec4(colour * alpha, alpha);
                }
            }
            image.at(px, py) = glm::vec4(out);
            if (p.withDepth) image.depthAt(px, py) = depth;
        }
    return image;
}

}  // namespace kdswap
