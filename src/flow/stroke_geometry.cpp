// Cutting strokes to a brick and widening them into ribbons (see stroke_geometry.h).
#include "src/flow/stroke_geometry.h"

#include <algorithm>
#include <cmath>

namespace kdswap {
namespace {

// The shortest segment on screen, in pixels.
constexpr double kMinPixels = 6.0;

// A ramp for the speed: dark blue, through teal and green, to yellow (viridis' ends).
glm::vec3 speedRamp(float x) {
    static const glm::vec3 stops[] = {{0.27f, 0.00f, 0.33f},
                                      {0.23f, 0.32f, 0.55f},
                                      {0.13f, 0.57f, 0.55f},
                                      {0.37f, 0.79f, 0.38f},
                                      {0.99f, 0.91f, 0.14f}};
    const float f = std::clamp(x, 0.0f, 1.0f) * 4.0f;
    const int i = std::min(3, static_cast<int>(f));
    return glm::mix(stops[i], stops[i + 1], f - static_cast<float>(i));
}

}  // namespace

std::vector<StrokePiece> strokePieces(const std::vector<Stroke>& strokes, double minSegment) {
    std::vector<StrokePiece> out;
    for (const Stroke& s : strokes) {
        const std::size_t n = s.points.size();
        if (n < 2) continue;
        std::vector<double> length(n, 0.0);
        for (std::size_t i = 1; i < n; ++i)
            length[i] = length[i - 1] + glm::length(s.points[i] - s.points[i - 1]);
        if (!(length.back() > 0.0)) continue;
        // The points kept: the tail, each first one a segment's length on, the head.
        std::vector<std::size_t> kept{0};
        for (std::size_t i = 1; i + 1 < n; ++i)
            if (length[i] - length[kept.back()] >= minSegment) kept.push_back(i);
        if (kept.size() > 1 && length.back() - length[kept.back()] < 0.5 * minSegment)
            kept.back() = n - 1;
        else
            kept.push_back(n - 1);
        StrokePiece piece;
        for (std::size_t k = 0; k < kept.size(); ++k) {
            const std::size_t i = kept[k];
            const std::size_t j = k + 1 < kept.size() ? kept[k + 1] : kept[k - 1];
            const glm::dvec3 d =
                k + 1 < kept.size() ? s.points[j] - s.points[i] : s.points[i] - s.points[j];
            StrokePoint p;
            p.world = s.points[i];
            p.along = static_cast<float>(length[i] / length.back());
            p.speed = s.speeds[i];
            p.tangent = glm::length(d) > 0.0 ? glm::vec3(glm::normalize(d)) : glm::vec3(0.0f);
            piece.push_back(p);
        }
        out.push_back(std::move(piece));
    }
    return out;
}

float strokeWidth(float along, const Strokes& style) {
    return style.width * (0.35f + 0.65f * along);
}

glm::vec4 strokeColour(const StrokePoint& p, const Strokes& style, float speedMax) {
    glm::vec3 c;
    switch (style.colourMode) {
        case StrokeColour::Pencil:
            c = glm::vec3(0.16f, 0.16f, 0.19f);
            break;
        case StrokeColour::Speed:
            c = speedRamp(speedMax > 0.0f ? p.speed / speedMax : 0.0f);
            break;
        case StrokeColour::Direction:
            c = glm::abs(p.tangent);
            break;
        case StrokeColour::Fixed:
            c = style.colour;
            break;
    }
    // The tail fades: opacity from 15 % at the tail to all of it at the head.
    return {c, style.opacity * (0.15f + 0.85f * p.along)};
}

std::vector<StrokeVertex> strokeRibbons(const std::vector<StrokePiece>& pieces,
                                        const CameraFrame& camera, int width, int height,
                                        const Rect& rect, const Box3d& region, const Strokes& style,
                                        float speedMax) {
    std::vector<StrokeVertex> out;
    if (rect.empty()) return out;
    struct Projected {
        glm::dvec2 pixel;  // frame pixels, y down
        double depth;      // view depth
        bool visible;
    };
    const auto project = [&](glm::dvec3 world) {
        const glm::dvec3 v = world - camera.eye;
        const double t = glm::dot(v, camera.forward);
        const bool visible = camera.orthographic || t > 1e-6 * glm::length(v);
        const double w = camera.orthographic ? 1.0 : t;
        const glm::dvec2 ndc(glm::dot(v, camera.right) / (w * camera.halfWidth),
                             glm::dot(v, camera.up) / (w * camera.halfHeight));
        return Projected{{(ndc.x + 1.0) * 0.5 * width, (1.0 - ndc.y) * 0.5 * height}, t, visible};
    };
    const auto corner = [&](const Projected& p, glm::dvec2 offset, const glm::vec4& rgba,
                            float across) {
        const double w = camera.orthographic ? 1.0 : p.depth;
        const glm::dvec2 q = p.pixel + offset;
        StrokeVertex v;
        v.position[0] = static_cast<float>((2.0 * q.x / width - 1.0) * w);
        v.position[1] = static_cast<float>((2.0 * q.y / height - 1.0) * w);
        v.position[2] = 0.0f;
        v.position[3] = static_cast<float>(w);
        v.depth = static_cast<float>(p.depth);
        const float a = rgba.a;
        v.rgba[0] = rgba.r * a, v.rgba[1] = rgba.g * a, v.rgba[2] = rgba.b * a, v.rgba[3] = a;
        v.across = across;
        return v;
    };
    const double reach = 0.5 * strokeWidth(1.0f, style) + 1.0;
    for (const StrokePiece& piece : pieces) {
        // On screen, segments of kMinPixels at least: the points between are skipped (a stroke
        // is smooth at that scale, and each segment costs two triangles).
        std::vector<std::size_t> kept;
        std::vector<Projected> where;
        for (std::size_t i = 0; i < piece.size(); ++i) {
            const Projected p = project(piece[i].world);
            const bool last = i + 1 == piece.size();
            if (!kept.empty() && !last && p.visible && where.back().visible &&
                glm::length(p.pixel - where.back().pixel) < kMinPixels)
                continue;
            kept.push_back(i);
            where.push_back(p);
        }
        for (std::size_t k = 0; k + 1 < kept.size(); ++k) {
            const std::size_t i = kept[k], j = kept[k + 1];
            const Projected& a = where[k];
            const Projected& b = where[k + 1];
            if (!a.visible || !b.visible) continue;
            // Only the segments whose ribbon can reach the rectangle.
            const glm::dvec2 lo = glm::min(a.pixel, b.pixel) - reach;
            const glm::dvec2 hi = glm::max(a.pixel, b.pixel) + reach;
            if (hi.x < rect.x0 || hi.y < rect.y0 || lo.x > rect.x1 || lo.y > rect.y1) continue;
            // ... and a point of the region: a pixel's world size at the far end's depth.
            const double pixel = 2.0 * camera.halfWidth / width *
                                 (camera.orthographic ? 1.0 : std::max(a.depth, b.depth));
            const double margin = 2.0 * reach * pixel;
            const glm::dvec3 wlo = glm::min(piece[i].world, piece[j].world) - margin;
            const glm::dvec3 whi = glm::max(piece[i].world, piece[j].world) + margin;
            if (glm::any(glm::lessThan(whi, region.lo)) ||
                glm::any(glm::greaterThan(wlo, region.hi)))
                continue;
            const glm::dvec2 d = b.pixel - a.pixel;
            const double len = glm::length(d);
            // The ribbon's side: perpendicular on screen (any, for a segment seen end on).
            const glm::dvec2 side = len > 1e-9 ? glm::dvec2(-d.y, d.x) / len : glm::dvec2(0, 1);
            const glm::dvec2 oa = side * (0.5 * strokeWidth(piece[i].along, style));
            const glm::dvec2 ob = side * (0.5 * strokeWidth(piece[j].along, style));
            const glm::vec4 ca = strokeColour(piece[i], style, speedMax);
            const glm::vec4 cb = strokeColour(piece[j], style, speedMax);
            const StrokeVertex q[4] = {corner(a, -oa, ca, -1.0f), corner(a, oa, ca, 1.0f),
                                       corner(b, -ob, cb, -1.0f), corner(b, ob, cb, 1.0f)};
            for (int c : {0, 1, 2, 2, 1, 3}) out.push_back(q[c]);
        }
    }
    return out;
}

}  // namespace kdswap
