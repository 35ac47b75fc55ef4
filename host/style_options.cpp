// The render method's and the clipping's flags (CLI11) and scene fields into RenderOptions.
#include "host/style_options.h"

#include <CLI/CLI.hpp>
#include <cmath>
#include <nlohmann/json.hpp>

#include "host/options.h"
#include "src/log.h"
#include "src/parse.h"

namespace kdswap::host {
namespace {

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

}  // namespace

StyleFlags::StyleFlags(CLI::App* r) {
    r->add_option("--method", method_, "Render method: raycast (default) or slice");
    r->add_option("--classification", classification_,
                  "Classification: pre (pre-integrated, default) or post");
    r->add_option("--early-termination", earlyTermination_,
                  "Stop a ray at this accumulated opacity (default 0.99; 1: never)");
    r->add_flag("--no-empty-space-skipping", noSkipping_,
                "Take every sample, empty or not (for measurements)");
    r->add_flag("--occlusion-pass,!--no-occlusion-pass", occlusion_,
                "Ray casting: rays stop at the opacity the bricks in front leave (default on)");
    r->add_option("--clip-plane", clipPlanes_,
                  "Clip plane px,py,pz,nx,ny,nz keeping the side the normal points to "
                  "(repeatable, up to 6)");
    r->add_option("--clip-box", clipBox_, "Keep only the world box x0,y0,z0,x1,y1,z1");
    r->add_flag("--no-capping", noCapping_, "Cut faces show nothing (default: the data)");
}

void StyleFlags::apply(const CLI::App* r, RenderOptions& o) const {
    if (r->count("--method")) o.method = parseMethod(method_, "--method");
    if (r->count("--classification"))
        o.classification = parseClassification(classification_, "--classification"),
        o.classificationGiven = true;
    if (r->count("--early-termination"))
        o.earlyTermination = earlyTermination(earlyTermination_, "--early-termination");
    if (noSkipping_) o.emptySpaceSkipping = false;
    if (r->count("--occlusion-pass") || r->count("--no-occlusion-pass"))
        o.occlusionPass = occlusion_;
    if (!clipPlanes_.empty()) {
        if (clipPlanes_.size() > static_cast<std::size_t>(kMaxClipPlanes))
            throw Error(fmt("--clip-plane: ", clipPlanes_.size(), " planes; expected at most ",
                            kMaxClipPlanes));
        o.clip.planeCount = static_cast<int>(clipPlanes_.size());
        for (std::size_t i = 0; i < clipPlanes_.size(); ++i) {
            const auto v =
                parseNumbers(clipPlanes_[i], "--clip-plane", 6, "six numbers px,py,pz,nx,ny,nz");
            o.clip.planes[i] = planeOf({v[0], v[1], v[2]}, {v[3], v[4], v[5]},
                                       fmt("--clip-plane '", clipPlanes_[i], "'"));
        }
    }
    if (r->count("--clip-box")) {
        const auto v = parseNumbers(clipBox_, "--clip-box", 6, "six numbers x0,y0,z0,x1,y1,z1");
        o.clip.box = true;
        o.clip.boxWorld = boxOf(v, fmt("--clip-box '", clipBox_, "'"));
    }
    if (noCapping_) o.clip.capping = false;
}

void applySceneMethod(const Json& r, const std::string& what, RenderOptions& o) {
    if (r.contains("method"))
        o.method = parseMethod(string(r["method"], what + ".method"), what + ".method");
    if (r.contains("classification"))
        o.classification = parseClassification(
            string(r["classification"], what + ".classification"), what + ".classification"),
        o.classificationGiven = true;
    if (r.contains("early_termination"))
        o.earlyTermination =
            earlyTermination(number(r["early_termination"], what + ".early_termination"),
                             what + ".early_termination");
    if (r.contains("empty_space_skipping"))
        o.emptySpaceSkipping = boolean(r["empty_space_skipping"], what + ".empty_space_skipping");
    if (r.contains("occlusion_pass"))
        o.occlusionPass = boolean(r["occlusion_pass"], what + ".occlusion_pass");
}

void applySceneClip(const Json& c, const std::string& what, RenderOptions& o) {
    checkKeys(c, what, {"planes", "box", "capping"});
    if (c.contains("planes")) {
        const Json& list = c["planes"];
        const std::string w = what + ".planes";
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
    }
    if (c.contains("box") && c["box"].is_null()) {
        o.clip.box = false;  // null: no box (the viewer's box switched off)
    } else if (c.contains("box")) {
        o.clip.box = true;
        o.clip.boxWorld =
            boxOf(numbers(c["box"], what + ".box", 6, "[x0, y0, z0, x1, y1, z1]"), what + ".box");
    }
    if (c.contains("capping")) o.clip.capping = boolean(c["capping"], what + ".capping");
}

}  // namespace kdswap::host
