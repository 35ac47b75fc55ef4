// The rows of the scene-wide parameter table (see scene_parameters.h): each field's flag,
// scene key, check, writer and viewer key.
#include <cmath>
#include <nlohmann/json.hpp>

#include "host/options.h"
#include "host/scene_parameters.h"
#include "src/log.h"
#include "src/parse.h"
#include "src/volume_parameters.h"

namespace kdswap::host {
namespace {

using Texts = std::vector<std::string>;
using P = SceneParameter;

// The last text a flag was given (a flag given twice: the last wins, as CLI11 does).
const std::string& last(const Texts& t) { return t.back(); }

// Range checks, made where each value is read so that the line names the flag or the scene
// field it came from.
float checked(double v, bool ok, const std::string& what, const char* expected) {
    if (!ok || !std::isfinite(v)) throw Error(fmt(what, " ", v, ": expected ", expected));
    return static_cast<float>(v);
}
float earlyTermination(double v, const std::string& what) {
    return checked(v, v > 0.0 && v <= 1.0, what, "an opacity in (0, 1] (1: never)");
}
ClipPlane planeOf(const glm::dvec3& point, const glm::dvec3& normal, const std::string& what) {
    const double n = glm::length(normal);
    if (!(n > 0.0)) throw Error(fmt(what, ": the normal is zero; expected a direction"));
    return {point, normal / n};
}
Box3d boxOf(const std::vector<double>& v, const std::string& what) {
    const Box3d box{{v[0], v[1], v[2]}, {v[3], v[4], v[5]}};
    if (!(box.lo.x < box.hi.x && box.lo.y < box.hi.y && box.lo.z < box.hi.z))
        throw Error(fmt(what, ": expected x0,y0,z0,x1,y1,z1 with x0 < x1, y0 < y1, z0 < z1"));
    return box;
}
ExrPixel exrPixelOf(const std::string& p, const std::string& what) {
    if (p != "half" && p != "float")
        throw Error(fmt(what, " '", p, "': expected 'half' or 'float'"));
    return p == "half" ? ExrPixel::Half : ExrPixel::Float;
}
BrickResolution brickResOf(const Json& b, const std::string& what) {
    return parseBrickRes(b.is_string() ? b.get<std::string>() : b.dump(), what);
}

P value(const char* flag, const char* key, const char* help,
        void (*fromText)(const Texts&, const std::string&, RenderOptions&),
        void (*fromJson)(const Json&, const std::string&, const std::string&, RenderOptions&),
        Json (*toJson)(const RenderOptions&)) {
    P p{flag, key, help};
    p.fromText = fromText;
    p.fromJson = fromJson;
    p.toJson = toJson;
    return p;
}
P fixed(P p) {
    p.live = false;
    return p;
}
P shown(P p, const char* viewer, Json (*viewerJson)(const RenderOptions&, const RenderParams&)) {
    p.viewer = viewer;
    p.viewerJson = viewerJson;
    return p;
}
P switched(P p, const char* offFlag = nullptr) {
    p.isSwitch = true;
    p.offFlag = offFlag;
    return p;
}

// The camera: position, focal point, view up, and the projection (a parallel scale selects
// the parallel one on the command line; the scene says parallel_projection).
std::vector<P> cameraRows() {
    return {
        value(
            "--camera-position", "camera.position", "Camera position x,y,z",
            [](const Texts& t, const std::string& w, RenderOptions& o) {
                o.camera.position = parseVec3(last(t), w), o.cameraGiven.position = true;
            },
            [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                o.camera.position = vec3(j, w), o.cameraGiven.position = true;
            },
            [](const RenderOptions& o) { return vec3Json(o.camera.position); }),
        value(
            "--camera-focal-point", "camera.focal_point", "Camera focal point x,y,z",
            [](const Texts& t, const std::string& w, RenderOptions& o) {
                o.camera.focalPoint = parseVec3(last(t), w), o.cameraGiven.focalPoint = true;
            },
            [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                o.camera.focalPoint = vec3(j, w), o.cameraGiven.focalPoint = true;
            },
            [](const RenderOptions& o) { return vec3Json(o.camera.focalPoint); }),
        value(
            "--camera-view-up", "camera.view_up", "Camera view up x,y,z",
            [](const Texts& t, const std::string& w, RenderOptions& o) {
                o.camera.viewUp = parseVec3(last(t), w), o.cameraGiven.viewUp = true;
            },
            [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                o.camera.viewUp = vec3(j, w), o.cameraGiven.viewUp = true;
            },
            [](const RenderOptions& o) { return vec3Json(o.camera.viewUp); }),
        value(
            nullptr, "camera.parallel_projection", "", nullptr,
            [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                o.camera.parallelProjection = boolean(j, w);
            },
            [](const RenderOptions& o) { return Json(o.camera.parallelProjection); }),
        value(
            "--parallel-scale", "camera.parallel_scale",
            "Orthographic half-height (selects parallel projection)",
            [](const Texts& t, const std::string& w, RenderOptions& o) {
                o.camera.parallelProjection = true;
                o.camera.parallelScale = parseNumber(last(t), w, "a number");
                o.cameraGiven.parallelScale = true;
            },
            [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                o.camera.parallelScale = number(j, w), o.cameraGiven.parallelScale = true;
            },
            [](const RenderOptions& o) {
                return o.camera.parallelProjection ? Json(o.camera.parallelScale) : Json();
            }),
        value(
            "--view-angle", "camera.view_angle",
            "Perspective vertical view angle, degrees (default 30)",
            [](const Texts& t, const std::string& w, RenderOptions& o) {
                o.camera.parallelProjection = false;
                o.camera.viewAngle = parseNumber(last(t), w, "a number");
            },
            [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                o.camera.viewAngle = number(j, w);
            },
            [](const RenderOptions& o) {
                return o.camera.parallelProjection ? Json() : Json(o.camera.viewAngle);
            }),
    };
}

// The render method and the sampling (docs/styles.md).
std::vector<P> renderRows() {
    return {
        // The viewer shows the sampling and the classification the frame resolves them to.
        shown(value(
                  "--sample-distance", "render.sample_distance",
                  "World distance between slices (default: smallest spacing)",
                  [](const Texts& t, const std::string& w, RenderOptions& o) {
                      o.sampleDistance = parseNumber(last(t), w, "a positive number");
                  },
                  [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                      o.sampleDistance = number(j, w);
                  },
                  [](const RenderOptions& o) {
                      return o.sampleDistance ? Json(*o.sampleDistance) : Json();
                  }),
              "sample_distance",
              [](const RenderOptions&, const RenderParams& f) { return Json(f.sampleDistance); }),
        value(
            "--opacity-unit-distance", "render.opacity_unit_distance",
            "Scalar opacity unit distance (default: mean spacing)",
            [](const Texts& t, const std::string& w, RenderOptions& o) {
                o.opacityUnitDistance = parseNumber(last(t), w, "a positive number");
            },
            [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                o.opacityUnitDistance = number(j, w);
            },
            [](const RenderOptions& o) {
                return o.opacityUnitDistance ? Json(*o.opacityUnitDistance) : Json();
            }),
        value(
            nullptr, "render.depth_threshold", "", nullptr,
            [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                o.depthThreshold = static_cast<float>(number(j, w));
            },
            [](const RenderOptions& o) { return Json(o.depthThreshold); }),
        shown(
            value(
                "--method", "render.method", "Render method: raycast (default) or slice",
                [](const Texts& t, const std::string& w, RenderOptions& o) {
                    o.method = parseMethod(last(t), w);
                },
                [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                    o.method = parseMethod(string(j, w), w);
                },
                [](const RenderOptions& o) { return Json(methodName(o.method)); }),
            "method",
            [](const RenderOptions& o, const RenderParams&) { return Json(methodName(o.method)); }),
        shown(value(
                  "--classification", "render.classification",
                  "Classification: pre (pre-integrated, default) or post",
                  [](const Texts& t, const std::string& w, RenderOptions& o) {
                      o.classification = parseClassification(last(t), w);
                      o.classificationGiven = true;
                  },
                  [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                      o.classification = parseClassification(string(j, w), w);
                      o.classificationGiven = true;
                  },
                  [](const RenderOptions& o) {
                      return o.classificationGiven ? Json(classificationName(o.classification))
                                                   : Json();
                  }),
              "classification",
              [](const RenderOptions&, const RenderParams& f) {
                  return Json(classificationName(f.classification));
              }),
        value(
            "--early-termination", "render.early_termination",
            "Stop a ray at this accumulated opacity (default 0.99; 1: never)",
            [](const Texts& t, const std::string& w, RenderOptions& o) {
                o.earlyTermination = earlyTermination(parseNumber(last(t), w, "a number"), w);
            },
            [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                o.earlyTermination = earlyTermination(number(j, w), w);
            },
            [](const RenderOptions& o) { return Json(o.earlyTermination); }),
        switched(value(
            "--no-empty-space-skipping", "render.empty_space_skipping",
            "Take every sample, empty or not (for measurements)",
            [](const Texts&, const std::string&, RenderOptions& o) {
                o.emptySpaceSkipping = false;
            },
            [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                o.emptySpaceSkipping = boolean(j, w);
            },
            [](const RenderOptions& o) { return Json(o.emptySpaceSkipping); })),
        switched(value(
                     "--occlusion-pass", "render.occlusion_pass",
                     "Ray casting: rays stop at the opacity the bricks in front leave (default on)",
                     [](const Texts& t, const std::string&, RenderOptions& o) {
                         o.occlusionPass = last(t) == "on";
                     },
                     [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                         o.occlusionPass = boolean(j, w);
                     },
                     [](const RenderOptions& o) { return Json(o.occlusionPass); }),
                 "--no-occlusion-pass"),
        fixed(value(
            "--brick-res", "render.brick_res", "Samples per brick axis, or native (default 256)",
            [](const Texts& t, const std::string& w, RenderOptions& o) {
                o.brickRes = parseBrickRes(last(t), w);
            },
            [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                o.brickRes = brickResOf(j, w);
            },
            [](const RenderOptions& o) {
                return o.brickRes.native ? Json("native") : Json(o.brickRes.res);
            })),
    };
}

// The clipping (docs/styles.md): planes, a box, caps.
std::vector<P> clipRows() {
    P planes = value(
        "--clip-plane", "clip.planes",
        "Clip plane px,py,pz,nx,ny,nz keeping the side the normal points to (repeatable, up to "
        "6)",
        [](const Texts& t, const std::string& w, RenderOptions& o) {
            if (t.size() > static_cast<std::size_t>(kMaxClipPlanes))
                throw Error(fmt(w, ": ", t.size(), " planes; expected at most ", kMaxClipPlanes));
            o.clip.planeCount = static_cast<int>(t.size());
            for (std::size_t i = 0; i < t.size(); ++i) {
                const auto v = parseNumbers(t[i], w, 6, "six numbers px,py,pz,nx,ny,nz");
                o.clip.planes[i] =
                    planeOf({v[0], v[1], v[2]}, {v[3], v[4], v[5]}, fmt(w, " '", t[i], "'"));
            }
        },
        [](const Json& list, const std::string& w, const std::string&, RenderOptions& o) {
            if (!list.is_array() || list.size() > static_cast<std::size_t>(kMaxClipPlanes))
                throw Error(fmt(w, ": expected a list of at most ", kMaxClipPlanes,
                                " {\"point\": [x, y, z], \"normal\": [x, y, z]}"));
            o.clip.planeCount = static_cast<int>(list.size());
            for (std::size_t i = 0; i < list.size(); ++i) {
                const std::string wi = fmt(w, "[", i, "]");
                checkKeys(list[i], wi, {"point", "normal"});
                if (!list[i].contains("point") || !list[i].contains("normal"))
                    throw Error(fmt(wi, ": expected both 'point' and 'normal'"));
                o.clip.planes[i] = planeOf(vec3(list[i]["point"], wi + ".point"),
                                           vec3(list[i]["normal"], wi + ".normal"), wi);
            }
        },
        [](const RenderOptions& o) {
            Json list = Json::array();
            for (int i = 0; i < o.clip.planeCount; ++i)
                list.push_back({{"point", vec3Json(o.clip.planes[i].point)},
                                {"normal", vec3Json(o.clip.planes[i].normal)}});
            return list;
        });
    planes.repeatable = true;
    return {
        planes,
        value(
            "--clip-box", "clip.box", "Keep only the world box x0,y0,z0,x1,y1,z1",
            [](const Texts& t, const std::string& w, RenderOptions& o) {
                const auto v = parseNumbers(last(t), w, 6, "six numbers x0,y0,z0,x1,y1,z1");
                o.clip.box = true;
                o.clip.boxWorld = boxOf(v, fmt(w, " '", last(t), "'"));
            },
            [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                o.clip.box = !j.is_null();  // null: no box (the viewer's box switched off)
                if (o.clip.box)
                    o.clip.boxWorld = boxOf(numbers(j, w, 6, "[x0, y0, z0, x1, y1, z1]"), w);
            },
            [](const RenderOptions& o) {
                const Box3d& b = o.clip.boxWorld;
                return o.clip.box ? Json::array({b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z})
                                  : Json();
            }),
        switched(value(
            "--no-capping", "clip.capping", "Cut faces show nothing (default: the data)",
            [](const Texts&, const std::string&, RenderOptions& o) { o.clip.capping = false; },
            [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                o.clip.capping = boolean(j, w);
            },
            [](const RenderOptions& o) { return Json(o.clip.capping); })),
    };
}

// The image, the animation and where the frames go.
std::vector<P> imageRows() {
    return {
        shown(value(
                  "--size", "image.size", "Image size WxH (default 512x512)",
                  [](const Texts& t, const std::string& w, RenderOptions& o) {
                      parseSize(last(t), w, o);
                  },
                  [](const Json& s, const std::string& w, const std::string&, RenderOptions& o) {
                      if (!s.is_array() || s.size() != 2)
                          throw Error(fmt(w, ": expected [width, height]"));
                      o.width = integer(s[0], w);
                      o.height = integer(s[1], w);
                  },
                  [](const RenderOptions& o) {
                      return Json::array({o.width, o.height});
                  }),
              "size",
              [](const RenderOptions& o, const RenderParams&) {
                  return Json::array({o.width, o.height});
              }),
        value(
            "--background", "image.background", "Background r,g,b in [0,1] (PNG)",
            [](const Texts& t, const std::string& w, RenderOptions& o) {
                const auto b = parseNumbers(last(t), w, 3, "three numbers r,g,b in [0,1]");
                o.background = glm::vec3(b[0], b[1], b[2]);
            },
            [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                o.background = glm::vec3(vec3(j, w));
            },
            [](const RenderOptions& o) { return vec3Json(o.background); }),
        fixed(value(
            "--frames", "animation.frames", "Frames to render (default 1)",
            [](const Texts& t, const std::string& w, RenderOptions& o) {
                o.frames = parseInt(last(t), w, "an integer");
            },
            [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                o.frames = integer(j, w);
            },
            [](const RenderOptions& o) { return Json(o.frames); })),
        fixed(value(
            "--orbit", "animation.orbit", "Total azimuth in degrees over the frames",
            [](const Texts& t, const std::string& w, RenderOptions& o) {
                o.orbitDegrees = parseNumber(last(t), w, "a number");
            },
            [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                o.orbitDegrees = number(j, w);
            },
            [](const RenderOptions& o) { return Json(o.orbitDegrees); })),
        fixed(value(
            "--time-per-frame", "animation.time_per_frame",
            "Time steps each frame advances every series (default 0)",
            [](const Texts& t, const std::string& w, RenderOptions& o) {
                o.timePerFrame = parseInt(last(t), w, "an integer");
            },
            [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                o.timePerFrame = integer(j, w);
            },
            [](const RenderOptions& o) { return Json(o.timePerFrame); })),
        fixed(value(
            "--out", "output.path", "Output .png or .exr (frames get _NNNN)",
            [](const Texts& t, const std::string&, RenderOptions& o) { o.out = last(t); },
            [](const Json& j, const std::string& w, const std::string& folder, RenderOptions& o) {
                o.out = sceneRelative(folder, string(j, w));
            },
            [](const RenderOptions& o) { return Json(absolutePath(o.out)); })),
        fixed(value(
            "--stats", "output.stats", "Write per-phase timings as JSON",
            [](const Texts& t, const std::string&, RenderOptions& o) { o.stats = last(t); },
            [](const Json& j, const std::string& w, const std::string& folder, RenderOptions& o) {
                o.stats = sceneRelative(folder, string(j, w));
            },
            [](const RenderOptions& o) {
                return o.stats.empty() ? Json() : Json(absolutePath(o.stats));
            })),
        fixed(value(
            "--exr-pixel", "output.exr_pixel", "EXR pixel type: half or float (default float)",
            [](const Texts& t, const std::string& w, RenderOptions& o) {
                o.exrPixel = exrPixelOf(last(t), w);
            },
            [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                o.exrPixel = exrPixelOf(string(j, w), w);
            },
            [](const RenderOptions& o) {
                return Json(o.exrPixel == ExrPixel::Half ? "half" : "float");
            })),
        fixed(switched(value(
            "--depth", "output.depth", "EXR: add the depth of the first opaque sample (Z)",
            [](const Texts&, const std::string&, RenderOptions& o) { o.depth = true; },
            [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                o.depth = boolean(j, w);
            },
            [](const RenderOptions& o) { return Json(o.depth); }))),
    };
}

std::vector<P> makeTable() {
    std::vector<P> rows = {shown(
        value(
            "--fusion", "fusion",
            "How several volumes combine: alternate, intermix (default), weight, channels or "
            "priority",
            [](const Texts& t, const std::string& w, RenderOptions& o) {
                o.fusion = parseFusion(last(t), w);
            },
            [](const Json& j, const std::string& w, const std::string&, RenderOptions& o) {
                o.fusion = parseFusion(string(j, w), w);
            },
            [](const RenderOptions& o) { return Json(fusionName(o.fusion)); }),
        "fusion",
        [](const RenderOptions& o, const RenderParams&) { return Json(fusionName(o.fusion)); })};
    for (const std::vector<P>& part : {cameraRows(), renderRows(), clipRows(), imageRows()})
        rows.insert(rows.end(), part.begin(), part.end());
    return rows;
}

}  // namespace

const std::vector<SceneParameter>& sceneParameters() {
    static const std::vector<SceneParameter> table = makeTable();
    return table;
}

}  // namespace kdswap::host
