// Style flags (CLI11) and scene fields (nlohmann-json) into RenderOptions.
#include "host/style_options.h"

#include <CLI/CLI.hpp>
#include <cmath>

#include "host/options.h"
#include "src/log.h"

namespace kdswap::host {
namespace {

glm::vec3 colour3(const std::string& text, const std::string& what) {
    const auto v = parseNumbers(text, what, 3, "three numbers r,g,b in [0,1]");
    for (double c : v)
        if (c < 0.0 || c > 1.0) throw Error(fmt(what, " '", text, "': expected r,g,b in [0,1]"));
    return {v[0], v[1], v[2]};
}

glm::vec3 colour3(const Json& j, const std::string& what) {
    const auto v = numbers(j, what, 3, "[r, g, b] in [0,1]");
    for (double c : v)
        if (c < 0.0 || c > 1.0) throw Error(fmt(what, ": expected [r, g, b] in [0,1]"));
    return {v[0], v[1], v[2]};
}

// Range checks, made where each value is read so that the line names the flag or the scene
// field it came from.
float checked(double v, bool ok, const std::string& what, const char* expected) {
    if (!ok || !std::isfinite(v)) throw Error(fmt(what, " ", v, ": expected ", expected));
    return static_cast<float>(v);
}
float nonNegative(double v, const std::string& what) {
    return checked(v, v >= 0.0, what, "a number ≥ 0");
}
float positive(double v, const std::string& what) {
    return checked(v, v > 0.0, what, "a positive number");
}
float earlyTermination(double v, const std::string& what) {
    return checked(v, v > 0.0 && v <= 1.0, what, "an opacity in (0, 1] (1: never)");
}
float silhouetteThreshold(double v, const std::string& what) {
    return checked(v, v > 0.0 && v <= 1.0, what, "a number in (0, 1]");
}
float silhouetteGradient(double v, const std::string& what) {
    return checked(v, v >= 0.0, what, "a |gradient| ≥ 0 (0: the default)");
}
float strength(double v, const std::string& what) {
    return checked(v, v >= 0.0 && v <= 1.0, what, "a number in [0, 1]");
}

// "VALUE" or "VALUE:r,g,b,a" (default colour: white, opaque).
Isosurface parseIso(const std::string& text, const std::string& what) {
    Isosurface iso;
    const auto colon = text.find(':');
    iso.value =
        static_cast<float>(parseNumber(text.substr(0, colon), what, "VALUE or VALUE:r,g,b,a"));
    if (colon != std::string::npos) {
        const std::string colour = text.substr(colon + 1);
        std::vector<double> c;
        try {
            c = parseNumbers(colour, what, 4, "VALUE:r,g,b,a");
        } catch (const Error&) {
            throw Error(fmt(what, " '", text, "': expected VALUE:r,g,b,a"));
        }
        for (double x : c)
            if (x < 0.0 || x > 1.0)
                throw Error(fmt(what, " '", text, "': expected r,g,b,a in [0,1]"));
        iso.rgba = glm::vec4(c[0], c[1], c[2], c[3]);
    }
    return iso;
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
    r->add_option("--projection", projection_, "composite (default), mip, minip or average");
    r->add_option("--shading", shading_, "Shading: none (default), phong or gooch");
    r->add_option("--lighting", lighting_,
                  "Blinn-Phong terms ambient,diffuse,specular,shininess (default "
                  "0.25,0.75,0.3,24)");
    r->add_option("--light", light_,
                  "headlight (default: fixed to the camera) or a world direction x,y,z "
                  "towards the light");
    r->add_option("--gooch-cool", goochCool_, "Gooch cool colour r,g,b (default 0,0,0.55)");
    r->add_option("--gooch-warm", goochWarm_, "Gooch warm colour r,g,b (default 0.3,0.3,0)");
    r->add_option("--gooch-alpha", goochAlpha_, "Gooch: share of the colour in the cool tone");
    r->add_option("--gooch-beta", goochBeta_, "Gooch: share of the colour in the warm tone");
    r->add_flag("--silhouettes", silhouettes_, "Darken where the surface turns from the view");
    r->add_option("--silhouette-color", silColor_, "Silhouette colour r,g,b (default black)");
    r->add_option("--silhouette-threshold", silThreshold_,
                  "|n·V| below which silhouettes start, (0,1] (default 0.4)");
    r->add_option("--silhouette-sharpness", silSharpness_, "Silhouette edge sharpness (default 2)");
    r->add_option("--silhouette-gradient", silGradient_,
                  "|gradient| where silhouettes are full (default: 10% of the TF range per voxel)");
    r->add_option("--gradient-opacity", gradient_,
                  "Gradient-magnitude opacity: ramp, step, or a JSON file with Points");
    r->add_flag("--depth-cue", depthCue_, "Colour and fade with the distance to the viewer");
    r->add_option("--depth-cue-near", cueNear_, "Depth cue near colour r,g,b (1,0.95,0.85)");
    r->add_option("--depth-cue-far", cueFar_, "Depth cue far colour r,g,b (0.45,0.55,0.85)");
    r->add_option("--depth-cue-range", cueRange_,
                  "Depth cue view-depth range near,far (default: the volume's depth)");
    r->add_option("--depth-cue-strength", cueStrength_, "Depth cue strength in [0,1] (0.7)");
    r->add_option("--iso", isos_, "Isosurface VALUE[:r,g,b,a] (repeatable, up to 4)");
    r->add_option("--clip-plane", clipPlanes_,
                  "Clip plane px,py,pz,nx,ny,nz keeping the side the normal points to "
                  "(repeatable, up to 6)");
    r->add_option("--clip-box", clipBox_, "Keep only the world box x0,y0,z0,x1,y1,z1");
    r->add_flag("--no-capping", noCapping_, "Cut faces show nothing (default: the data)");
}

void StyleFlags::apply(const CLI::App* r, RenderOptions& o) const {
    VolumeStyle& st = o.style;
    if (r->count("--method")) o.method = parseMethod(method_, "--method");
    if (r->count("--classification"))
        o.classification = parseClassification(classification_, "--classification"),
        o.classificationGiven = true;
    if (r->count("--early-termination"))
        o.earlyTermination = earlyTermination(earlyTermination_, "--early-termination");
    if (noSkipping_) o.emptySpaceSkipping = false;
    if (r->count("--occlusion-pass") || r->count("--no-occlusion-pass"))
        o.occlusionPass = occlusion_;
    if (r->count("--projection")) st.projection = parseProjection(projection_, "--projection");
    if (r->count("--shading")) st.shading = parseShading(shading_, "--shading");
    if (r->count("--lighting")) {
        const auto v = parseNumbers(lighting_, "--lighting", 4,
                                    "four numbers ambient,diffuse,specular,shininess");
        if (!(v[0] >= 0.0 && v[1] >= 0.0 && v[2] >= 0.0 && v[3] > 0.0))
            throw Error(fmt("--lighting ", lighting_,
                            ": expected ambient, diffuse, specular ≥ 0 and shininess > 0"));
        st.lighting.ambient = static_cast<float>(v[0]);
        st.lighting.diffuse = static_cast<float>(v[1]);
        st.lighting.specular = static_cast<float>(v[2]);
        st.lighting.shininess = static_cast<float>(v[3]);
    }
    if (r->count("--light")) {
        if (light_ == "headlight") {
            st.lighting.headlight = true;
        } else {
            const glm::dvec3 d = parseVec3(light_, "--light");
            if (!(glm::length(d) > 0.0))
                throw Error("--light: the direction is zero; expected headlight or x,y,z");
            st.lighting.headlight = false;
            st.lighting.direction = glm::vec3(glm::normalize(d));
        }
    }
    if (r->count("--gooch-cool")) st.gooch.cool = colour3(goochCool_, "--gooch-cool");
    if (r->count("--gooch-warm")) st.gooch.warm = colour3(goochWarm_, "--gooch-warm");
    if (r->count("--gooch-alpha")) st.gooch.alpha = nonNegative(goochAlpha_, "--gooch-alpha");
    if (r->count("--gooch-beta")) st.gooch.beta = nonNegative(goochBeta_, "--gooch-beta");
    Silhouettes& sil = st.silhouettes;
    if (silhouettes_) sil.enabled = true;
    if (r->count("--silhouette-color")) sil.colour = colour3(silColor_, "--silhouette-color");
    if (r->count("--silhouette-threshold"))
        sil.threshold = silhouetteThreshold(silThreshold_, "--silhouette-threshold");
    if (r->count("--silhouette-sharpness"))
        sil.sharpness = positive(silSharpness_, "--silhouette-sharpness");
    if (r->count("--silhouette-gradient"))
        sil.gradient = silhouetteGradient(silGradient_, "--silhouette-gradient");
    if (r->count("--gradient-opacity")) {
        o.gradientOpacity = gradient_;
        o.gradientOpacityJson.clear();
        o.gradientOpacityWhat = "--gradient-opacity";
        st.gradientOpacity = true;
    }
    DepthCue& cue = st.depthCue;
    if (depthCue_) cue.enabled = true;
    if (r->count("--depth-cue-near")) cue.nearColour = colour3(cueNear_, "--depth-cue-near");
    if (r->count("--depth-cue-far")) cue.farColour = colour3(cueFar_, "--depth-cue-far");
    if (r->count("--depth-cue-range")) {
        const auto v = parseNumbers(cueRange_, "--depth-cue-range", 2, "two numbers near,far");
        if (!(v[0] < v[1]))
            throw Error(fmt("--depth-cue-range '", cueRange_, "': expected near < far"));
        cue.near = static_cast<float>(v[0]);
        cue.far = static_cast<float>(v[1]);
        o.depthCueRangeGiven = true;
    }
    if (r->count("--depth-cue-strength"))
        cue.strength = strength(cueStrength_, "--depth-cue-strength");
    if (!isos_.empty()) {
        if (isos_.size() > static_cast<std::size_t>(kMaxIsosurfaces))
            throw Error(
                fmt("--iso: ", isos_.size(), " isosurfaces; expected at most ", kMaxIsosurfaces));
        st.isoCount = static_cast<int>(isos_.size());
        for (std::size_t i = 0; i < isos_.size(); ++i) st.iso[i] = parseIso(isos_[i], "--iso");
    }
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

void applySceneStyle(const Json& s, const std::string& what, const std::string& folder,
                     VolumeOptions& o) {
    checkKeys(s, what,
              {"projection", "shading", "lighting", "gooch", "silhouettes", "gradient_opacity",
               "depth_cue", "isosurfaces"});
    VolumeStyle& st = o.style;
    if (s.contains("projection"))
        st.projection =
            parseProjection(string(s["projection"], what + ".projection"), what + ".projection");
    if (s.contains("shading"))
        st.shading = parseShading(string(s["shading"], what + ".shading"), what + ".shading");
    if (s.contains("lighting")) {
        const Json& l = s["lighting"];
        const std::string w = what + ".lighting";
        checkKeys(l, w, {"ambient", "diffuse", "specular", "shininess", "light"});
        Lighting& lt = st.lighting;
        if (l.contains("ambient"))
            lt.ambient = nonNegative(number(l["ambient"], w + ".ambient"), w + ".ambient");
        if (l.contains("diffuse"))
            lt.diffuse = nonNegative(number(l["diffuse"], w + ".diffuse"), w + ".diffuse");
        if (l.contains("specular"))
            lt.specular = nonNegative(number(l["specular"], w + ".specular"), w + ".specular");
        if (l.contains("shininess"))
            lt.shininess = positive(number(l["shininess"], w + ".shininess"), w + ".shininess");
        if (l.contains("light")) {
            const Json& light = l["light"];
            if (light.is_string() && light.get<std::string>() == "headlight") {
                lt.headlight = true;
            } else {
                const glm::dvec3 d = vec3(light, w + ".light (\"headlight\" or [x, y, z])");
                if (!(glm::length(d) > 0.0))
                    throw Error(fmt(w,
                                    ".light: the direction is zero; expected \"headlight\" "
                                    "or [x, y, z]"));
                lt.headlight = false;
                lt.direction = glm::vec3(glm::normalize(d));
            }
        }
    }
    if (s.contains("gooch")) {
        const Json& g = s["gooch"];
        const std::string w = what + ".gooch";
        checkKeys(g, w, {"cool", "warm", "alpha", "beta"});
        if (g.contains("cool")) st.gooch.cool = colour3(g["cool"], w + ".cool");
        if (g.contains("warm")) st.gooch.warm = colour3(g["warm"], w + ".warm");
        if (g.contains("alpha"))
            st.gooch.alpha = nonNegative(number(g["alpha"], w + ".alpha"), w + ".alpha");
        if (g.contains("beta"))
            st.gooch.beta = nonNegative(number(g["beta"], w + ".beta"), w + ".beta");
    }
    if (s.contains("silhouettes")) {
        const Json& j = s["silhouettes"];
        const std::string w = what + ".silhouettes";
        Silhouettes& sil = st.silhouettes;
        if (j.is_boolean()) {
            sil.enabled = j.get<bool>();
        } else {
            checkKeys(j, w, {"enabled", "color", "threshold", "sharpness", "gradient"});
            sil.enabled = j.contains("enabled") ? boolean(j["enabled"], w + ".enabled") : true;
            if (j.contains("color")) sil.colour = colour3(j["color"], w + ".color");
            if (j.contains("threshold"))
                sil.threshold =
                    silhouetteThreshold(number(j["threshold"], w + ".threshold"), w + ".threshold");
            if (j.contains("sharpness"))
                sil.sharpness =
                    positive(number(j["sharpness"], w + ".sharpness"), w + ".sharpness");
            if (j.contains("gradient"))
                sil.gradient =
                    silhouetteGradient(number(j["gradient"], w + ".gradient"), w + ".gradient");
        }
    }
    if (s.contains("gradient_opacity")) {
        const Json& g = s["gradient_opacity"];
        const std::string w = what + ".gradient_opacity";
        if (g.is_boolean() && !g.get<bool>()) {
            // Off (the viewer's "none").
            o.gradientOpacity.clear();
            o.gradientOpacityJson.clear();
        } else if (g.is_string()) {
            const std::string spec = g.get<std::string>();
            const bool preset =
                spec.find('/') == std::string::npos && spec.find('.') == std::string::npos;
            o.gradientOpacity = preset || spec[0] == '/' ? spec : folder + "/" + spec;
            o.gradientOpacityJson.clear();
            o.gradientOpacityWhat = w;
        } else if (g.is_object() || g.is_array()) {
            o.gradientOpacityJson = g.dump();
            o.gradientOpacityWhat = w;
            o.gradientOpacity.clear();
        } else {
            throw Error(fmt(w, ": expected \"ramp\", \"step\", a file name, {\"Points\": [...]} ",
                            "or false"));
        }
        st.gradientOpacity = !(g.is_boolean() && !g.get<bool>());
    }
    if (s.contains("depth_cue")) {
        const Json& j = s["depth_cue"];
        const std::string w = what + ".depth_cue";
        DepthCue& cue = st.depthCue;
        if (j.is_boolean()) {
            cue.enabled = j.get<bool>();
        } else {
            checkKeys(j, w, {"enabled", "near_color", "far_color", "range", "strength"});
            cue.enabled = j.contains("enabled") ? boolean(j["enabled"], w + ".enabled") : true;
            if (j.contains("near_color"))
                cue.nearColour = colour3(j["near_color"], w + ".near_color");
            if (j.contains("far_color")) cue.farColour = colour3(j["far_color"], w + ".far_color");
            if (j.contains("range")) {
                const auto v = numbers(j["range"], w + ".range", 2, "[near, far]");
                if (!(v[0] < v[1])) throw Error(fmt(w, ".range: expected [near, far], near < far"));
                cue.near = static_cast<float>(v[0]);
                cue.far = static_cast<float>(v[1]);
                o.depthCueRangeGiven = true;
            }
            if (j.contains("strength"))
                cue.strength = strength(number(j["strength"], w + ".strength"), w + ".strength");
        }
    }
    if (s.contains("isosurfaces")) {
        const Json& list = s["isosurfaces"];
        const std::string w = what + ".isosurfaces";
        if (!list.is_array() || list.size() > static_cast<std::size_t>(kMaxIsosurfaces))
            throw Error(fmt(w, ": expected a list of at most ", kMaxIsosurfaces,
                            " {\"value\": v, \"color\": [r, g, b, a]}"));
        st.isoCount = static_cast<int>(list.size());
        for (std::size_t i = 0; i < list.size(); ++i) {
            const std::string wi = fmt(w, "[", i, "]");
            checkKeys(list[i], wi, {"value", "color"});
            if (!list[i].contains("value")) throw Error(fmt(wi, ": missing field 'value'"));
            Isosurface& iso = st.iso[i];
            iso = Isosurface{};
            iso.value = static_cast<float>(number(list[i]["value"], wi + ".value"));
            if (list[i].contains("color")) {
                const auto c = numbers(list[i]["color"], wi + ".color", 4, "[r, g, b, a] in [0,1]");
                for (double x : c)
                    if (x < 0.0 || x > 1.0)
                        throw Error(fmt(wi, ".color: expected [r, g, b, a] in [0,1]"));
                iso.rgba = glm::vec4(c[0], c[1], c[2], c[3]);
            }
        }
    }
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

void validateStyle(const RenderOptions& o) {
    const int m = o.volumeCount();
    for (int i = 0; i < m; ++i) {
        const VolumeStyle& st = o.volumeAt(i).style;
        const std::string which = m > 1 ? fmt("volume ", i + 1, ": ") : std::string();
        if (st.projection != Projection::Composite && st.isoCount > 0)
            throw Error(fmt(which, "isosurfaces (--iso, volume.style.isosurfaces) need the ",
                            "composite projection (--projection, volume.style.projection), not ",
                            projectionName(st.projection)));
        if (st.isoCount > 0 && o.volumeAt(i).label)
            throw Error(fmt(which, "isosurfaces (--iso) of a label map (--label): its values are ",
                            "categories, not a field; give the labels opacity instead"));
        if (m == 1) continue;
        // Fused projections (docs/fusion.md): one projection for all, three values a pixel.
        if (st.projection != o.style.projection)
            throw Error(fmt(which, "projection ", projectionName(st.projection),
                            " but volume 1's is ", projectionName(o.style.projection),
                            ": fused volumes are projected together; give every volume the "
                            "same --projection"));
        if (st.projection != Projection::Composite && m > 3)
            throw Error(fmt("projection ", projectionName(st.projection), ": at most 3 volumes ",
                            "are fused into one projection (one colour channel each), not ", m));
    }
    if (m > 1 && o.classificationGiven && o.classification == Classification::Pre)
        throw Error(
            "--classification pre: several volumes are fused per sample with post-"
            "classification (the default for them); drop the flag or pass post");
    // One volume takes the fused sample too when it is a label map or temporal.
    if (o.classificationGiven && o.classification == Classification::Pre && (o.label || o.temporal))
        throw Error(fmt("--classification pre: a ",
                        o.label ? "label map" : "temporally enhanced volume",
                        " is classified per sample (post-classification, the default for it); ",
                        "drop the flag or pass post"));
}

}  // namespace kdswap::host
