// The scene writer (see scene_writer.h): the inverse of applySceneJson, field for field.
#include "host/scene_writer.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "src/log.h"
#include "src/render_style.h"
#include "src/volume.h"
#include "src/volume_parameters.h"

namespace kdswap::host {
namespace {

using Json = nlohmann::json;

Json vec3(const glm::dvec3& v) { return Json::array({v.x, v.y, v.z}); }
Json vec3(const glm::vec3& v) { return Json::array({v.x, v.y, v.z}); }

// What the volume is, then the table's fields (the style, visibility, the label map, the weight,
// the time step, temporal enhancement).
Json volumeJson(const VolumeOptions& v) {
    Json j = volumeParametersJson(v);
    j["path"] = absolutePath(v.volume);
    if (v.raw) {
        const RawLayout& r = *v.raw;
        j["raw"] = {{"dims", Json::array({r.dims.x, r.dims.y, r.dims.z})},
                    {"type", scalarTypeName(r.type)},
                    {"spacing", vec3(r.spacing)},
                    {"endian", r.bigEndian ? "big" : "little"},
                    {"skip", r.skipBytes}};
    }
    if (v.transform) {
        Json rows = Json::array();
        for (int r = 0; r < 4; ++r)
            rows.push_back(Json::array({(*v.transform)[0][r], (*v.transform)[1][r],
                                        (*v.transform)[2][r], (*v.transform)[3][r]}));
        j["transform"] = rows;
    }
    if (!v.transferFunction.empty() || !v.transferFunctionJson.empty()) {
        const std::string& f = v.transferFunction;
        const bool preset = f.find('/') == std::string::npos && f.find('.') == std::string::npos;
        j["transfer_function"] =
            !f.empty() ? Json(preset ? f : absolutePath(f)) : Json::parse(v.transferFunctionJson);
    }
    if (!v.series.empty()) {
        Json series = Json::array();
        for (const std::string& s : v.series) series.push_back(absolutePath(s));
        j["series"] = series;
    }
    return j;
}

}  // namespace

Json cameraJson(const Camera& c) {
    Json camera = {{"position", vec3(c.position)},
                   {"focal_point", vec3(c.focalPoint)},
                   {"view_up", vec3(c.viewUp)},
                   {"parallel_projection", c.parallelProjection}};
    if (c.parallelProjection)
        camera["parallel_scale"] = c.parallelScale;
    else
        camera["view_angle"] = c.viewAngle;
    return camera;
}

Json sceneJson(const RenderOptions& o, const Camera& c) {
    Json volumes = Json::array();
    for (int i = 0; i < o.volumeCount(); ++i) volumes.push_back(volumeJson(o.volumes[i]));
    const Json camera = cameraJson(c);
    Json render = {{"method", methodName(o.method)},
                   {"early_termination", o.earlyTermination},
                   {"empty_space_skipping", o.emptySpaceSkipping},
                   {"occlusion_pass", o.occlusionPass},
                   {"depth_threshold", o.depthThreshold},
                   {"brick_res", o.brickRes.native ? Json("native") : Json(o.brickRes.res)}};
    if (o.classificationGiven) render["classification"] = classificationName(o.classification);
    if (o.sampleDistance) render["sample_distance"] = *o.sampleDistance;
    if (o.opacityUnitDistance) render["opacity_unit_distance"] = *o.opacityUnitDistance;
    Json planes = Json::array();
    for (int i = 0; i < o.clip.planeCount; ++i)
        planes.push_back(
            {{"point", vec3(o.clip.planes[i].point)}, {"normal", vec3(o.clip.planes[i].normal)}});
    Json clip = {{"planes", planes}, {"capping", o.clip.capping}};
    if (o.clip.box) {
        const Box3d& b = o.clip.boxWorld;
        clip["box"] = Json::array({b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z});
    }
    Json output = {{"path", absolutePath(o.out)},
                   {"exr_pixel", o.exrPixel == ExrPixel::Half ? "half" : "float"},
                   {"depth", o.depth}};
    if (!o.stats.empty()) output["stats"] = absolutePath(o.stats);
    return {
        {"volumes", volumes},
        {"fusion", fusionName(o.fusion)},
        {"camera", camera},
        {"render", render},
        {"clip", clip},
        {"image", {{"size", Json::array({o.width, o.height})}, {"background", vec3(o.background)}}},
        {"animation",
         {{"frames", o.frames}, {"orbit", o.orbitDegrees}, {"time_per_frame", o.timePerFrame}}},
        {"output", output}};
}

void writeSceneFile(const std::string& path, const RenderOptions& o, const Camera& camera) {
    const std::string tmp = path + ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary);
        out << sceneJson(o, camera).dump(2) << "\n";
        out.close();
        if (!out) {
            std::remove(tmp.c_str());
            throw Error(fmt(path, ": cannot write: ", std::strerror(errno)));
        }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        const std::string reason = std::strerror(errno);
        std::remove(tmp.c_str());
        throw Error(fmt(path, ": cannot write: ", reason));
    }
}

}  // namespace kdswap::host
