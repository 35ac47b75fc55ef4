// The scene writer (see scene_writer.h): the inverse of applySceneJson, field for field.
#include "host/scene_writer.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "host/scene_parameters.h"
#include "src/log.h"
#include "src/parse.h"
#include "src/render_style.h"
#include "src/volume.h"
#include "src/volume_parameters.h"

namespace kdswap::host {
namespace {

using Json = nlohmann::json;

// What the volume is, then the table's fields (the style, visibility, the label map, the weight,
// the time step, temporal enhancement).
Json volumeJson(const VolumeOptions& v) {
    Json j = volumeParametersJson(v);
    j["path"] = absolutePath(v.volume);
    if (v.raw) {
        const RawLayout& r = *v.raw;
        j["raw"] = {{"dims", Json::array({r.dims.x, r.dims.y, r.dims.z})},
                    {"type", scalarTypeName(r.type)},
                    {"spacing", vec3Json(r.spacing)},
                    {"endian", r.bigEndian ? "big" : "little"},
                    {"skip", r.skipBytes},
                    {"components", r.components}};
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
        j["transfer_function"] = !f.empty() ? Json(isPresetName(f) ? f : absolutePath(f))
                                            : Json::parse(v.transferFunctionJson);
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
    RenderOptions o;
    o.camera = c;
    return sceneParametersJson(o)["camera"];
}

Json sceneJson(const RenderOptions& o, const Camera& c) {
    RenderOptions withCamera = o;
    withCamera.camera = c;
    Json scene = sceneParametersJson(withCamera);
    Json volumes = Json::array();
    for (int i = 0; i < o.volumeCount(); ++i) volumes.push_back(volumeJson(o.volumes[i]));
    scene["volumes"] = volumes;
    return scene;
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
