// Slice polygons: plane–box intersection, projection to the screen, clipping to the brick's
// rectangle, triangle fans.
#include "node/slicing.h"

#include <algorithm>
#include <cmath>

#include "src/log.h"

namespace kdswap::node {

Box3d worldFromIndex(const IndexFrame& index, const Box3d& indexBox) {
    const glm::dvec3 a = index.origin + indexBox.lo * index.spacing;
    const glm::dvec3 b = index.origin + indexBox.hi * index.spacing;
    return {glm::min(a, b), glm::max(a, b)};
}

Rect screenRect(const CameraFrame& frame, const Box3d& world, int width, int height) {
    const Rect full{0, 0, width, height};
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (int i = 0; i < 8; ++i) {
        const glm::dvec3 v = world.corner(i) - frame.eye;
        const double z = glm::dot(v, frame.forward);
        if (!frame.orthographic && z <= 0.0) return full;
        const double w = frame.orthographic ? 1.0 : z;
        const glm::dvec2 ndc(glm::dot(v, frame.right) / (w * frame.halfWidth),
                             glm::dot(v, frame.up) / (w * frame.halfHeight));
        // Continuous pixel coordinates, y down: pixel centre (px + ½, py + ½).
        const double px = (ndc.x + 1.0) * 0.5 * width;
        const double py = (1.0 - ndc.y) * 0.5 * height;
        x0 = std::min(x0, px);
        x1 = std::max(x1, px);
        y0 = std::min(y0, py);
        y1 = std::max(y1, py);
    }
    // Grown by a pixel; clamp in double before converting so huge values cannot overflow.
    const auto clampTo = [](double v, int hi) {
        return static_cast<int>(std::clamp(v, 0.0, static_cast<double>(hi)));
    };
    Rect r{clampTo(std::floor(x0) - 1.0, width), clampTo(std::floor(y0) - 1.0, height),
           clampTo(std::ceil(x1) + 1.0, width), clampTo(std::ceil(y1) + 1.0, height)};
    return r.intersect(full);
}

namespace {

// Sutherland–Hodgman against one half plane, keeping points with coordinate `axis` on the
// `keepBelow` side of `limit`.
void clipPolygon(std::vector<glm::dvec2>& poly, int axis, double limit, bool keepBelow) {
    std::vector<glm::dvec2> out;
    const auto inside = [&](const glm::dvec2& p) {
        return keepBelow ? p[axis] <= limit : p[axis] >= limit;
    };
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const glm::dvec2& a = poly[i];
        const glm::dvec2& b = poly[(i + 1) % poly.size()];
        const bool ia = inside(a), ib = inside(b);
        if (ia) out.push_back(a);
        if (ia != ib) {
            const double f = (limit - a[axis]) / (b[axis] - a[axis]);
            out.push_back(a + (b - a) * f);
        }
    }
    poly.swap(out);
}

void store(float* dst, const glm::dvec3& v) {
    dst[0] = static_cast<float>(v.x);
    dst[1] = static_cast<float>(v.y);
    dst[2] = static_cast<float>(v.z);
}

}  // namespace

std::vector<SliceVertex> sliceTriangles(const CameraFrame& frame, const IndexFrame& index,
                                        const Box3d& ownedIndex, double ds, int width, int height,
                                        const Rect& rect) {
    KDSWAP_CHECK(ds > 0.0);
    std::vector<SliceVertex> vertices;
    if (rect.empty()) return vertices;
    // The quarter-voxel growth is margin for rounding: polygons only provide coverage.
    const Box3d grown{ownedIndex.lo - 0.25, ownedIndex.hi + 0.25};
    const Box3d world = worldFromIndex(index, grown);
    double corners[8];
    double tmin = 1e300, tmax = -1e300;
    for (int i = 0; i < 8; ++i) {
        corners[i] = frame.depthOf(world.corner(i));
        tmin = std::min(tmin, corners[i]);
        tmax = std::max(tmax, corners[i]);
    }
    long long kmin = static_cast<long long>(std::ceil(tmin / ds));
    const long long kmax = static_cast<long long>(std::floor(tmax / ds));
    if (!frame.orthographic) kmin = std::max(kmin, 1LL);  // t > 0 only
    // Index coordinates of p = pointAt(ndc, t), affine in ndc on each plane:
    //   perspective   q = (eye − o)/s + t·F/s + ndc.x·t·hw·R/s + ndc.y·t·hh·U/s
    //   orthographic  q = (eye − o)/s + t·F/s + ndc.x·hw·R/s + ndc.y·hh·U/s
    const glm::dvec3 qEye = (frame.eye - index.origin) / index.spacing;
    const glm::dvec3 qForward = frame.forward / index.spacing;
    const glm::dvec3 qRight = frame.halfWidth * frame.right / index.spacing;
    const glm::dvec3 qUp = frame.halfHeight * frame.up / index.spacing;
    const double rw = rect.width(), rh = rect.height();
    std::vector<glm::dvec2> poly;
    for (long long k = kmax; k >= kmin; --k) {  // back to front
        const double t = static_cast<double>(k) * ds;
        // Plane ∩ box: the points where the plane cuts the 12 edges.
        poly.clear();
        for (int i = 0; i < 8; ++i) {
            for (int bit = 1; bit < 8; bit <<= 1) {
                if (i & bit) continue;
                const int j = i | bit;
                const double da = corners[i] - t, db = corners[j] - t;
                if ((da < 0.0) == (db < 0.0)) continue;
                const glm::dvec3 a = world.corner(i), b = world.corner(j);
                const glm::dvec3 p = a + (b - a) * (da / (da - db));
                const glm::dvec3 v = p - frame.eye;
                const double w = frame.orthographic ? 1.0 : t;
                const glm::dvec2 ndc(glm::dot(v, frame.right) / (w * frame.halfWidth),
                                     glm::dot(v, frame.up) / (w * frame.halfHeight));
                // Viewport coordinates of the rectangle, FBO row j = frame row y0 + j (the
                // read-back then lands in the frame in row order).
                poly.emplace_back((ndc.x + 1.0) * 0.5 * width - rect.x0,
                                  (1.0 - ndc.y) * 0.5 * height - rect.y0);
            }
        }
        if (poly.size() < 3) continue;
        // Convex polygon: order the cut points by angle about their centroid.
        glm::dvec2 centroid(0.0);
        for (const glm::dvec2& p : poly) centroid += p;
        centroid /= static_cast<double>(poly.size());
        std::sort(poly.begin(), poly.end(), [&](const glm::dvec2& a, const glm::dvec2& b) {
            return std::atan2(a.y - centroid.y, a.x - centroid.x) <
                   std::atan2(b.y - centroid.y, b.x - centroid.x);
        });
        // Keep coordinates bounded (near planes of perspective views project far out).
        clipPolygon(poly, 0, -1.0, false);
        clipPolygon(poly, 0, rw + 1.0, true);
        clipPolygon(poly, 1, -1.0, false);
        clipPolygon(poly, 1, rh + 1.0, true);
        if (poly.size() < 3) continue;
        SliceVertex sv{};
        sv.depth = static_cast<float>(t);
        store(sv.base, qEye + t * qForward);
        store(sv.dx, frame.orthographic ? qRight : t * qRight);
        store(sv.dy, frame.orthographic ? qUp : t * qUp);
        const auto emit = [&](const glm::dvec2& p) {
            sv.position[0] = static_cast<float>(2.0 * p.x / rw - 1.0);
            sv.position[1] = static_cast<float>(2.0 * p.y / rh - 1.0);
            vertices.push_back(sv);
        };
        for (std::size_t i = 1; i + 1 < poly.size(); ++i) {
            emit(poly[0]);
            emit(poly[i]);
            emit(poly[i + 1]);
        }
    }
    return vertices;
}

}  // namespace kdswap::node
