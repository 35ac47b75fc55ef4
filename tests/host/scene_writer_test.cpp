// The scene writer against the scene reader: a scene that sets every field to a value other
// than its default, read, written and read again, gives the same options, field by field (its
// directions are unit vectors, which normalising leaves as they are), so no field is
// forgotten on either side; the shipped scenes, written
// and read again, write the same JSON (up to the last bits of re-normalised clip normals).
#include "host/scene_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "host/command_line.h"
#include "host/options.h"
#include "host/scene_file.h"
#include "host/scene_parameters.h"
#include "src/log.h"

namespace kdswap::host {
namespace {

using Json = nlohmann::json;

// The same JSON up to the last bits of numbers (a normal normalised once more moves them).
bool near(const Json& a, const Json& b) {
    if (a.is_number() && b.is_number())
        return std::abs(a.get<double>() - b.get<double>()) <=
               1e-12 * std::max(1.0, std::abs(a.get<double>()));
    if (a.type() != b.type() || a.size() != b.size()) return false;
    if (a.is_object()) {
        for (auto it = a.begin(); it != a.end(); ++it)
            if (!b.contains(it.key()) || !near(it.value(), b[it.key()])) return false;
        return true;
    }
    if (a.is_array()) {
        for (std::size_t i = 0; i < a.size(); ++i)
            if (!near(a[i], b[i])) return false;
        return true;
    }
    return a == b;
}

RenderOptions read(const Json& scene) {
    RenderOptions o;
    applySceneJson(scene, "scene", "/", o);
    return o;
}

// Every field of a style (structs may hold padding: no memcmp).
void expectSameStyle(const VolumeStyle& a, const VolumeStyle& b) {
    EXPECT_EQ(a.projection, b.projection);
    EXPECT_EQ(a.shading, b.shading);
    EXPECT_EQ(a.lighting.ambient, b.lighting.ambient);
    EXPECT_EQ(a.lighting.diffuse, b.lighting.diffuse);
    EXPECT_EQ(a.lighting.specular, b.lighting.specular);
    EXPECT_EQ(a.lighting.shininess, b.lighting.shininess);
    EXPECT_EQ(a.lighting.headlight, b.lighting.headlight);
    EXPECT_EQ(a.lighting.direction, b.lighting.direction);
    EXPECT_EQ(a.gooch.cool, b.gooch.cool);
    EXPECT_EQ(a.gooch.warm, b.gooch.warm);
    EXPECT_EQ(a.gooch.alpha, b.gooch.alpha);
    EXPECT_EQ(a.gooch.beta, b.gooch.beta);
    EXPECT_EQ(a.silhouettes.enabled, b.silhouettes.enabled);
    EXPECT_EQ(a.silhouettes.colour, b.silhouettes.colour);
    EXPECT_EQ(a.silhouettes.threshold, b.silhouettes.threshold);
    EXPECT_EQ(a.silhouettes.sharpness, b.silhouettes.sharpness);
    EXPECT_EQ(a.silhouettes.gradient, b.silhouettes.gradient);
    EXPECT_EQ(a.depthCue.enabled, b.depthCue.enabled);
    EXPECT_EQ(a.depthCue.nearColour, b.depthCue.nearColour);
    EXPECT_EQ(a.depthCue.farColour, b.depthCue.farColour);
    EXPECT_EQ(a.depthCue.strength, b.depthCue.strength);
    EXPECT_EQ(a.depthCue.near, b.depthCue.near);
    EXPECT_EQ(a.depthCue.far, b.depthCue.far);
    EXPECT_EQ(a.gradientOpacity, b.gradientOpacity);
    EXPECT_EQ(a.gradientOpacityMax, b.gradientOpacityMax);
    EXPECT_EQ(a.density, b.density);
    ASSERT_EQ(a.isoCount, b.isoCount);
    for (int i = 0; i < a.isoCount; ++i) {
        EXPECT_EQ(a.iso[i].value, b.iso[i].value);
        EXPECT_EQ(a.iso[i].rgba, b.iso[i].rgba);
    }
}

void expectSameVolume(const VolumeOptions& a, const VolumeOptions& b) {
    EXPECT_EQ(a.volume, b.volume);
    expectSameStyle(a.style, b.style);
    EXPECT_EQ(a.transferFunction, b.transferFunction);
    EXPECT_EQ(a.transferFunctionJson.empty(), b.transferFunctionJson.empty());
    if (!a.transferFunctionJson.empty()) {
        EXPECT_EQ(Json::parse(a.transferFunctionJson), Json::parse(b.transferFunctionJson));
    }
    EXPECT_EQ(a.gradientOpacity, b.gradientOpacity);
    EXPECT_EQ(a.depthCueRangeGiven, b.depthCueRangeGiven);
    EXPECT_EQ(a.visible, b.visible);
    EXPECT_EQ(a.label, b.label);
    EXPECT_EQ(a.labelTable, b.labelTable);
    EXPECT_EQ(a.labelHide, b.labelHide);
    EXPECT_EQ(a.labelOpacity, b.labelOpacity);
    EXPECT_EQ(a.weightBy, b.weightBy);
    EXPECT_EQ(a.weightFile, b.weightFile);
    EXPECT_EQ(a.series, b.series);
    EXPECT_EQ(a.time, b.time);
    EXPECT_EQ(a.temporal, b.temporal);
    EXPECT_EQ(a.temporalColour, b.temporalColour);
    EXPECT_EQ(a.temporalBand.has_value(), b.temporalBand.has_value());
    EXPECT_EQ(a.temporalOpacity, b.temporalOpacity);
    EXPECT_EQ(a.temporalRateMax, b.temporalRateMax);
    EXPECT_EQ(a.raw.has_value(), b.raw.has_value());
    if (a.raw && b.raw) {
        EXPECT_EQ(a.raw->dims, b.raw->dims);
        EXPECT_EQ(a.raw->type, b.raw->type);
        EXPECT_EQ(a.raw->spacing, b.raw->spacing);
        EXPECT_EQ(a.raw->bigEndian, b.raw->bigEndian);
        EXPECT_EQ(a.raw->skipBytes, b.raw->skipBytes);
    }
    EXPECT_EQ(a.transform.has_value(), b.transform.has_value());
    if (a.transform && b.transform) {
        EXPECT_EQ(*a.transform, *b.transform);
    }
}

TEST(UnitSceneWriter, EveryFieldSurvivesTheRoundTrip) {
    const Json scene = Json::parse(R"({
      "volumes": [
        {"path": "/data/a.raw", "raw": {"dims": [4, 5, 6], "type": "i16", "spacing": [1, 2, 3],
                                       "endian": "big", "skip": 8},
         "transform": [[0, -1, 0, 5], [1, 0, 0, 6], [0, 0, 1, 7], [0, 0, 0, 1]],
         "transfer_function": {"RGBPoints": [0, 0, 0, 0, 9, 1, 0.5, 0], "Points": [0, 0, 0.5, 0, 9, 0.7, 0.5, 0]},
         "style": {"projection": "composite", "shading": "gooch",
                   "lighting": {"ambient": 0.1, "diffuse": 0.6, "specular": 0.5, "shininess": 12,
                                "light": [0, 0, 1]},
                   "gooch": {"cool": [0, 0.1, 0.6], "warm": [0.4, 0.3, 0], "alpha": 0.3, "beta": 0.6},
                   "silhouettes": {"enabled": true, "color": [0.1, 0, 0], "threshold": 0.3,
                                   "sharpness": 3, "gradient": 0.5},
                   "gradient_opacity": "ramp",
                   "depth_cue": {"enabled": true, "near_color": [1, 1, 0.9], "far_color": [0.3, 0.4, 0.9],
                                 "range": [10, 90], "strength": 0.5},
                   "isosurfaces": [{"value": 3, "color": [1, 0, 0, 0.5]}, {"value": 5, "color": [0, 1, 0, 1]}],
                   "density": 1.75},
         "visible": false, "time": 0},
        {"path": "/data/labels.nii", "label": {"table": "/data/labels.txt", "hide": [2, 7], "opacity": 0.4},
         "weight_by": {"volume": 1, "map": "/data/w.json"}, "style": {"shading": "phong"}},
        {"path": "/data/t%03d.nii", "series": ["/data/t000.nii", "/data/t001.nii"], "time": 1,
         "temporal": {"color": [0.2, 0.9, 0.1], "band": [0.1, 0.4], "opacity": "/data/o.json",
                      "rate_max": 2.5},
         "style": {"projection": "composite"}}
      ],
      "fusion": "weight",
      "camera": {"position": [1, 2, 3], "focal_point": [0, 0, 1], "view_up": [0, 0, 1],
                 "parallel_projection": true, "parallel_scale": 7.5},
      "render": {"sample_distance": 0.7, "opacity_unit_distance": 1.3, "depth_threshold": 0.4,
                 "method": "slice", "classification": "post", "early_termination": 0.9,
                 "empty_space_skipping": false, "occlusion_pass": false, "brick_res": 128},
      "clip": {"planes": [{"point": [1, 2, 3], "normal": [1, 0, 0]}, {"point": [0, 0, 0], "normal": [0, -1, 0]}],
               "box": [-1, -2, -3, 4, 5, 6], "capping": false},
      "image": {"size": [320, 200], "background": [0.1, 0.2, 0.3]},
      "animation": {"frames": 12, "orbit": 90, "time_per_frame": 2},
      "output": {"path": "/out/x.exr", "stats": "/out/s.json", "exr_pixel": "half", "depth": true}
    })");
    const RenderOptions a = read(scene);
    const Json written = sceneJson(a, a.camera);
    const RenderOptions b = read(written);
    // Every row of the scene-wide table is in this scene (a perspective camera writes its
    // view angle instead of the parallel scale), so a row without its reader or writer fails.
    for (const SceneParameter& p : sceneParameters()) {
        const std::string section = sceneSection(p), field = sceneField(p);
        const Json& in = section.empty() ? scene : scene[section];
        const Json& out = section.empty() ? written : written.at(section);
        if (std::string(p.key) != "camera.view_angle") {
            EXPECT_TRUE(in.contains(field)) << p.key;
            EXPECT_TRUE(out.contains(field)) << p.key;
        }
    }
    ASSERT_EQ(a.volumeCount(), b.volumeCount());
    for (int i = 0; i < a.volumeCount(); ++i) {
        SCOPED_TRACE(fmt("volume ", i + 1));
        expectSameVolume(a.volumes[i], b.volumes[i]);
    }
    EXPECT_EQ(a.fusion, b.fusion);
    EXPECT_EQ(a.brickRes.native, b.brickRes.native);
    EXPECT_EQ(a.brickRes.res, b.brickRes.res);
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    EXPECT_EQ(a.camera.position, b.camera.position);
    EXPECT_EQ(a.camera.focalPoint, b.camera.focalPoint);
    EXPECT_EQ(a.camera.viewUp, b.camera.viewUp);
    EXPECT_EQ(a.camera.parallelProjection, b.camera.parallelProjection);
    EXPECT_EQ(a.camera.parallelScale, b.camera.parallelScale);
    EXPECT_EQ(a.sampleDistance, b.sampleDistance);
    EXPECT_EQ(a.opacityUnitDistance, b.opacityUnitDistance);
    EXPECT_EQ(a.background, b.background);
    EXPECT_EQ(a.frames, b.frames);
    EXPECT_EQ(a.orbitDegrees, b.orbitDegrees);
    EXPECT_EQ(a.timePerFrame, b.timePerFrame);
    EXPECT_EQ(a.out, b.out);
    EXPECT_EQ(a.stats, b.stats);
    EXPECT_EQ(a.exrPixel, b.exrPixel);
    EXPECT_EQ(a.depth, b.depth);
    EXPECT_EQ(a.depthThreshold, b.depthThreshold);
    EXPECT_EQ(a.method, b.method);
    EXPECT_EQ(a.classification, b.classification);
    EXPECT_EQ(a.classificationGiven, b.classificationGiven);
    EXPECT_EQ(a.earlyTermination, b.earlyTermination);
    EXPECT_EQ(a.emptySpaceSkipping, b.emptySpaceSkipping);
    EXPECT_EQ(a.occlusionPass, b.occlusionPass);
    ASSERT_EQ(a.clip.planeCount, b.clip.planeCount);
    for (int i = 0; i < a.clip.planeCount; ++i) {
        EXPECT_EQ(a.clip.planes[i].point, b.clip.planes[i].point);
        EXPECT_EQ(a.clip.planes[i].normal, b.clip.planes[i].normal);
    }
    EXPECT_EQ(a.clip.box, b.clip.box);
    EXPECT_EQ(a.clip.boxWorld.lo, b.clip.boxWorld.lo);
    EXPECT_EQ(a.clip.boxWorld.hi, b.clip.boxWorld.hi);
    EXPECT_EQ(a.clip.capping, b.clip.capping);
    // And the written scene is a fixed point.
    EXPECT_EQ(sceneJson(b, b.camera), written);
}

TEST(UnitSceneWriter, ShippedScenesWriteTheSameAfterAReadBack) {
    int scenes = 0;
    for (const auto& entry : std::filesystem::directory_iterator(KDSWAP_SOURCE_DIR "/scenes")) {
        if (entry.path().extension() != ".json") continue;
        // scenes/ also holds maps the scenes name (ch2bet-mask.json): scenes have volumes.
        std::ifstream in(entry.path());
        const Json j = Json::parse(in, nullptr, false);
        if (!j.is_object() || !(j.contains("volume") || j.contains("volumes"))) continue;
        SCOPED_TRACE(entry.path().string());
        RenderOptions a;
        applySceneFile(entry.path().string(), a);
        const Json written = sceneJson(a, a.camera);
        const RenderOptions b = read(written);
        EXPECT_TRUE(near(sceneJson(b, b.camera), written)) << sceneJson(b, b.camera).dump();
        for (int i = 0; i < a.volumeCount(); ++i) expectSameVolume(a.volumes[i], b.volumes[i]);
        ++scenes;
    }
    EXPECT_GE(scenes, 6);
}

}  // namespace
}  // namespace kdswap::host
