// CPU reference volume renderer: per pixel, the global slicing planes that cut the ray inside
// the box, sampled and classified exactly as the GL renderer does, in double precision.
#include "src/reference_render.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "src/log.h"

namespace kdswap {

ReferenceParams referenceParams(const RenderParams& params, double sampleDistance) {
    ReferenceParams r;
    r.camera = params.camera;
    r.width = params.width;
    r.height = params.height;
    r.sampleDistance = sampleDistance > 0.0 ? sampleDistance : params.sampleDistance;
    r.opacityUnitDistance = params.opacityUnitDistance;
    r.withDepth = params.withDepth;
    r.depthThreshold = params.depthThreshold;
    return r;
}

namespace {

bool insideClosed(const Box3d& box, const glm::dvec3& p) {
    return p.x >= box.lo.x && p.y >= box.lo.y && p.z >= box.lo.z && p.x <= box.hi.x &&
           p.y <= box.hi.y && p.z <= box.hi.z;
}

// The view-depth interval [t0, t1] where p(t) = a + t·b lies in the box (slab method);
// empty when t0 > t1.
void clipRay(const Box3d& box, const glm::dvec3& a, const glm::dvec3& b, double* t0, double* t1) {
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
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
        if (ta > tb) std::swap(ta, tb);
        lo = std::max(lo, ta);
        hi = std::min(hi, tb);
    }
    *t0 = lo;
    *t1 = hi;
}

}  // namespace

Image renderReference(const ReferenceParams& params, const TransferFunction& tf,
                      const ScalarField& field, const Box3d& worldBox) {
    KDSWAP_CHECK(params.width > 0 && params.height > 0);
    KDSWAP_CHECK(params.sampleDistance > 0.0);
    KDSWAP_CHECK(params.opacityUnitDistance > 0.0);
    const CameraFrame frame =
        cameraFrame(params.camera, static_cast<double>(params.width) / params.height);
    const double ds = params.sampleDistance;
    Image image(params.width, params.height, params.withDepth);
    for (int py = 0; py < params.height; ++py) {
        for (int px = 0; px < params.width; ++px) {
            const glm::dvec2 ndc = pixelNdc(px, py, params.width, params.height);
            // p(t) = a + t·b, affine in the view depth for both projections.
            const glm::dvec3 a = frame.pointAt(ndc, 0.0);
            const glm::dvec3 b = frame.pointAt(ndc, 1.0) - a;
            double t0, t1;
            clipRay(worldBox, a, b, &t0, &t1);
            if (!frame.orthographic) t0 = std::max(t0, 0.0);
            if (!(t0 <= t1)) continue;
            // One plane beyond each end: the inside test below is the arbiter.
            const long long k0 = static_cast<long long>(std::ceil(t0 / ds)) - 1;
            const long long k1 = static_cast<long long>(std::floor(t1 / ds)) + 1;
            // Opacity correction exponent Δs·stepScale/u: the ray length between planes.
            const double exponent = ds * frame.stepScale(ndc) / params.opacityUnitDistance;
            glm::dvec4 sum(0.0);
            float depth = kNoDepth;
            for (long long k = k0; k <= k1 && sum.a < 1.0; ++k) {
                const double t = static_cast<double>(k) * ds;
                if (!frame.orthographic && t <= 0.0) continue;
                const glm::dvec3 p = frame.pointAt(ndc, t);
                if (!insideClosed(worldBox, p)) continue;
                const double v = field(p);
                if (!std::isfinite(v)) continue;
                const glm::vec4 c = tf.lookup(v);
                if (!(c.a > 0.0f)) continue;
                if (params.withDepth && depth == kNoDepth && c.a >= params.depthThreshold)
                    depth = static_cast<float>(t);
                // α' = 1 − (1 − α)^(Δs·stepScale/u), premultiplied, front to back.
                const double alpha = 1.0 - std::pow(1.0 - static_cast<double>(c.a), exponent);
                const glm::dvec4 s(glm::dvec3(c) * alpha, alpha);
                sum += (1.0 - sum.a) * s;
            }
            image.at(px, py) = glm::vec4(sum);
            if (params.withDepth) image.depthAt(px, py) = depth;
        }
    }
    return image;
}

}  // namespace kdswap
