// Each rank's image of the compositing benchmark (see bench_input.h).
#include "host/bench_input.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "compositor/agreement.h"
#include "compositor/frame_convert.h"
#include "src/camera.h"
#include "src/image.h"
#include "src/json_fields.h"
#include "src/kd_tree.h"
#include "src/log.h"
#include "src/parse.h"
#include "src/projection.h"

namespace kdswap::host::bench {
namespace {

using Json = nlohmann::json;
using namespace kdswap::comp;

// A covered pixel in the renderer's encoding for `op`: over, premultiplied colour·α; the
// projections (max, min, sum), a signed value in r (4·(colour.r − 0.65)·α, so that ranks
// differ in sign and the coverage rule matters), α in g, colour.b in b and α = 1 (a sample).
glm::vec4 coveredPixel(const BenchOptions& o, const glm::vec3& colour, float alpha) {
    if (o.op == "over") return glm::vec4(colour * alpha, alpha);
    return glm::vec4(4.0f * (colour.r - 0.65f) * alpha, alpha, colour.b, 1.0f);
}

// The k-d brick footprint of rank `rank`: rays through each pixel of its projected bounding
// rectangle against the brick's box; alpha = 1 − e^(−0.004·length), a per-rank colour
// (coveredPixel), depth = view depth of the entry point.
Image kdImage(const BenchOptions& o, int rank, int ranks, Rect& active, std::vector<int>& order,
              std::vector<std::pair<int, int>>& folds) {
    const auto d = parseNumbers(o.volumeDims, "--volume-dims", 3, "three integers X,Y,Z >= 1");
    const auto ang = parseNumbers(o.camera, "--camera", 2, "two angles azimuth,elevation");
    for (double v : d)
        if (v < 1 || v != std::floor(v) || v > 65536)
            throw Error(
                fmt("--volume-dims '", o.volumeDims, "': expected three integers X,Y,Z >= 1"));
    const glm::ivec3 dims{static_cast<int>(d[0]), static_cast<int>(d[1]), static_cast<int>(d[2])};
    const KdTree tree(dims, ranks);
    const Box3d world{glm::dvec3(0.0), glm::dvec3(dims - 1)};
    Camera cam = azimuth(resetCamera(world, Camera{}, CameraOverrides{}), ang[0]);
    {
        // Elevation: rotate the position about the focal point around the camera's right axis.
        const CameraFrame f = cameraFrame(cam, 1.0);
        const glm::dvec3 v = cam.position - cam.focalPoint, axis = f.right;
        const double a = glm::radians(ang[1]);
        cam.position = cam.focalPoint + v * std::cos(a) + glm::cross(axis, v) * std::sin(a) +
                       axis * glm::dot(axis, v) * (1.0 - std::cos(a));
        cam.viewUp = glm::normalize(glm::cross(f.right, cam.focalPoint - cam.position));
    }
    const CameraFrame frame = cameraFrame(cam, double(o.width) / o.height);
    order = tree.visibilityOrder(frame, glm::dvec3(0.0), glm::dvec3(1.0));
    folds = tree.deepestSiblingPairs();
    const Box3d box = tree.brick(rank, 0).ownedIndexRegion;
    Image image(o.width, o.height, o.depth);
    std::mt19937 rng(rank + 1);
    std::uniform_real_distribution<float> unit(0.3f, 1.0f);
    const glm::vec3 colour(unit(rng), unit(rng), unit(rng));
    active = {o.width, o.height, 0, 0};
    for (int y = 0; y < o.height; ++y)
        for (int x = 0; x < o.width; ++x) {
            const glm::dvec2 ndc = pixelNdc(x, y, o.width, o.height);
            const glm::dvec3 p0 = frame.pointAt(ndc, 0.0), dir = frame.pointAt(ndc, 1.0) - p0;
            double t0 = 0.0, t1 = 1e30;
            for (int k = 0; k < 3; ++k) {
                const double inv = 1.0 / dir[k];
                double a = (box.lo[k] - p0[k]) * inv, b = (box.hi[k] - p0[k]) * inv;
                if (a > b) std::swap(a, b);
                t0 = std::max(t0, a), t1 = std::min(t1, b);
            }
            if (!(t1 > t0)) continue;
            const float alpha = 1.0f - std::exp(-0.004f * float((t1 - t0) * glm::length(dir)));
            image.at(x, y) = coveredPixel(o, colour, alpha);
            if (o.depth) image.depthAt(x, y) = float(t0);
            active = {std::min(active.x0, x), std::min(active.y0, y), std::max(active.x1, x + 1),
                      std::max(active.y1, y + 1)};
        }
    if (active.empty()) active = {};
    return image;
}

Image denseImage(const BenchOptions& o, int rank, Rect& active) {
    Image image(o.width, o.height, o.depth);
    std::mt19937 rng(rank + 1);
    std::uniform_real_distribution<float> unit(0.1f, 0.9f);
    for (int y = 0; y < o.height; ++y)
        for (int x = 0; x < o.width; ++x) {
            const float a = unit(rng);
            image.at(x, y) = coveredPixel(o, glm::vec3(unit(rng), unit(rng), unit(rng)), a);
            if (o.depth) image.depthAt(x, y) = 10.0f * unit(rng);
        }
    active = image.bounds();
    return image;
}

// DIR/rank_<r>.exr and DIR/rank_<r>.json ({"active": [x0, y0, x1, y1], "position": i}).
Image dumpedImage(const BenchOptions& o, int rank, int ranks, Rect& active,
                  std::vector<int>& order) {
    order.assign(ranks, -1);
    Image mine;
    for (int r = 0; r < ranks; ++r) {
        const std::string json = fmt(o.from, "/rank_", r, ".json");
        std::ifstream in(json);
        if (!in) throw Error(fmt(json, ": cannot open (--from needs one dump per rank)"));
        Json j;
        try {
            in >> j;
            const int pos = j.at("position").get<int>();
            if (pos < 0 || pos >= ranks || order[pos] != -1)
                throw Error(fmt(json, ": field 'position': expected a distinct 0..", ranks - 1));
            order[pos] = r;
            if (r == rank) {
                const auto a = j.at("active").get<std::vector<int>>();
                if (a.size() != 4) throw Error(fmt(json, ": field 'active': expected 4 ints"));
                active = {a[0], a[1], a[2], a[3]};
            }
        } catch (const Json::exception& e) {
            throw Error(fmt(json, ": ", e.what()));
        }
    }
    mine = readImage(fmt(o.from, "/rank_", rank, ".exr"));
    return mine;
}

// The rank's own input, as makeInput describes; throws on bad input.
BenchInput readInput(const BenchOptions& o, const Communicator& comm, PixelFormat format) {
    const int P = comm.size(), me = comm.rank();
    BenchInput in;
    Rect active;
    in.order.resize(P);
    for (int i = 0; i < P; ++i) in.order[i] = i;
    Image source;
    if (!o.from.empty())
        source = dumpedImage(o, me, P, active, in.order);
    else if (o.fill == "kd")
        source = kdImage(o, me, P, active, in.order, in.folds);
    else if (o.fill == "dense")
        source = denseImage(o, me, active);
    else
        throw Error(fmt("--fill '", o.fill, "': expected kd or dense"));
    in.original = toFrame(source, active, format, o.depth);
    return in;
}

}  // namespace

std::optional<BenchInput> makeInput(const BenchOptions& o, const Communicator& comm,
                                    PixelFormat format) {
    std::string failure;
    std::optional<BenchInput> in;
    try {
        in = readInput(o, comm, format);
    } catch (const Error& e) {
        failure = e.what();
    }
    if (!agreeOnSuccess(comm, 0, failure)) in.reset();
    return in;
}

}  // namespace kdswap::host::bench
