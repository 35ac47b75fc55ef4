// The scene writer (see scene_writer.h): the inverse of applySceneJson, field for field.
#include "host/scene_writer.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "src/log.h"
#include "src/render_style.h"
#include "src/volume.h"

namespace kdswap::host {
namespace {

using Json = nlohmann::json;

Json vec3(const glm::dvec3& v) { return Json::array({v.x, v.y, v.z}); }
Json vec3(const glm::vec3& v) { return Json::array({v.x, v.y, v.z}); }

// Paths absolute, so that the scene loads from any folder; generator specs as they are.
std::string absolute(const std::string& path) {
    if (path.empty() || path[0] == '/' || path.find(':') != std::string::npos || path == "sphere" ||
        path == "marschner-lobb")
        return path;
    return std::filesystem::absolute(path).lexically_normal().string();
}

// A file path, a preset name, or an inline JSON object: what the options hold.
Json fileOrInline(const std::string& file, const std::string& inlineJson) {
    if (!file.empty()) {
        const bool preset =
            file.find('/') == std::string::npos && file.find('.') == std::string::npos;
        return preset ? file : absolute(file);
    }
    return Json::parse(inlineJson);
}

Json styleJson(const VolumeOptions& v) {
    const VolumeStyle& st = v.style;
    const Lighting& l = st.lighting;
    Json s = {{"projection", projectionName(st.projection)},
              {"shading", shadingName(st.shading)},
              {"lighting",
               {{"ambient", l.ambient},
                {"diffuse", l.diffuse},
                {"specular", l.specular},
                {"shininess", l.shininess},
                {"light", l.headlight ? Json("headlight") : vec3(l.direction)}}},
              {"gooch",
               {{"cool", vec3(st.gooch.cool)},
                {"warm", vec3(st.gooch.warm)},
                {"alpha", st.gooch.alpha},
                {"beta", st.gooch.beta}}}};
    const Silhouettes& sil = st.silhouettes;
    Json silhouettes = {{"enabled", sil.enabled},
                        {"color", vec3(sil.colour)},
                        {"threshold", sil.threshold},
                        {"sharpness", sil.sharpness}};
    if (sil.gradient > 0.0f) silhouettes["gradient"] = sil.gradient;
    s["silhouettes"] = silhouettes;
    if (st.gradientOpacity)
        s["gradient_opacity"] = fileOrInline(v.gradientOpacity, v.gradientOpacityJson);
    const DepthCue& cue = st.depthCue;
    Json depthCue = {{"enabled", cue.enabled},
                     {"near_color", vec3(cue.nearColour)},
                     {"far_color", vec3(cue.farColour)},
                     {"strength", cue.strength}};
    if (v.depthCueRangeGiven) depthCue["range"] = Json::array({cue.near, cue.far});
    s["depth_cue"] = depthCue;
    Json isos = Json::array();
    for (int i = 0; i < st.isoCount; ++i)
        isos.push_back({{"value", st.iso[i].value},
                        {"color", Json::array({st.iso[i].rgba.r, st.iso[i].rgba.g, st.iso[i].rgba.b,
                                               st.iso[i].rgba.a})}});
    s["isosurfaces"] = isos;
    return s;
}

Json volumeJson(const VolumeOptions& v) {
    Json j = {{"path", absolute(v.volume)},
              {"style", styleJson(v)},
              {"visible", v.visible},
              {"time", v.time}};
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
    if (!v.transferFunction.empty() || !v.transferFunctionJson.empty())
        j["transfer_function"] = fileOrInline(v.transferFunction, v.transferFunctionJson);
    if (v.label) {
        Json label = {{"hide", v.labelHide}, {"opacity", v.labelOpacity}};
        if (!v.labelTable.empty()) label["table"] = absolute(v.labelTable);
        j["label"] = label;
    } else {
        j["label"] = false;
    }
    if (v.weightBy >= 0)
        j["weight_by"] = {{"volume", v.weightBy + 1}, {"map", absolute(v.weightFile)}};
    if (!v.series.empty()) {
        Json series = Json::array();
        for (const std::string& s : v.series) series.push_back(absolute(s));
        j["series"] = series;
    }
    if (v.temporal) {
        Json t = {{"color", vec3(v.temporalColour)}};
        if (v.temporalBand) t["band"] = Json::array({v.temporalBand->x, v.temporalBand->y});
        if (!v.temporalOpacity.empty()) t["opacity"] = absolute(v.temporalOpacity);
        if (v.temporalRateMax > 0.0) t["rate_max"] = v.temporalRateMax;
        j["temporal"] = t;
    } else {
        j["temporal"] = false;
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
    for (int i = 0; i < o.volumeCount(); ++i) volumes.push_back(volumeJson(o.volumeAt(i)));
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
    Json output = {{"path", absolute(o.out)},
                   {"exr_pixel", o.exrPixel == ExrPixel::Half ? "half" : "float"},
                   {"depth", o.depth}};
    if (!o.stats.empty()) output["stats"] = absolute(o.stats);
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
