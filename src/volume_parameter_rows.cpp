// The rows of the table of a volume's user parameters (see volume_parameters.h): their
// factories by kind, the forms of the custom rows, and the table.
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "src/flow/derived_fields.h"
#include "src/log.h"
#include "src/parse.h"
#include "src/volume_parameter_factories.h"
#include "src/volume_parameters.h"

namespace kdswap {
using namespace rows;  // the row factories
namespace {

// The custom rows' forms.

// "VALUE" or "VALUE:r,g,b,a" (default colour: white, opaque).
Isosurface isoOfText(const std::string& text, const std::string& what) {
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

void isosOfText(const std::vector<std::string>& texts, const std::string& what, VolumeOptions& v) {
    if (texts.size() > static_cast<std::size_t>(kMaxIsosurfaces))
        throw Error(
            fmt(what, ": ", texts.size(), " isosurfaces; expected at most ", kMaxIsosurfaces));
    v.style.isoCount = static_cast<int>(texts.size());
    for (std::size_t i = 0; i < texts.size(); ++i) v.style.iso[i] = isoOfText(texts[i], what);
}

void isosOfJson(const Json& list, const std::string& w, const std::string&, VolumeOptions& v) {
    if (!list.is_array() || list.size() > static_cast<std::size_t>(kMaxIsosurfaces))
        throw Error(fmt(w, ": expected a list of at most ", kMaxIsosurfaces,
                        " {\"value\": v, \"color\": [r, g, b, a]}"));
    VolumeStyle& st = v.style;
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

Json isosJson(const VolumeOptions& v) {
    Json isos = Json::array();
    for (int i = 0; i < v.style.isoCount; ++i) {
        const glm::vec4 c = v.style.iso[i].rgba;
        isos.push_back({{"value", v.style.iso[i].value}, {"color", {c.r, c.g, c.b, c.a}}});
    }
    return isos;
}

void projectionOfText(const std::vector<std::string>& t, const std::string& what,
                      VolumeOptions& v) {
    v.style.projection = parseProjection(t.back(), what);
}
void projectionOfJson(const Json& j, const std::string& w, const std::string&, VolumeOptions& v) {
    v.style.projection = parseProjection(string(j, w), w);
}
Json projectionJson(const VolumeOptions& v) { return projectionName(v.style.projection); }

void shadingOfText(const std::vector<std::string>& t, const std::string& what, VolumeOptions& v) {
    v.style.shading = parseShading(t.back(), what);
}
void shadingOfJson(const Json& j, const std::string& w, const std::string&, VolumeOptions& v) {
    v.style.shading = parseShading(string(j, w), w);
}
Json shadingJson(const VolumeOptions& v) { return shadingName(v.style.shading); }

// --lighting a,d,s,n: the four Blinn–Phong rows at once.
void lightingOfText(const std::vector<std::string>& t, const std::string& what, VolumeOptions& o) {
    const std::string& text = t.back();
    const auto v = parseNumbers(text, what, 4, "four numbers ambient,diffuse,specular,shininess");
    if (!(v[0] >= 0.0 && v[1] >= 0.0 && v[2] >= 0.0 && v[3] > 0.0))
        throw Error(
            fmt(what, " ", text, ": expected ambient, diffuse, specular ≥ 0 and shininess > 0"));
    Lighting& l = o.style.lighting;
    l.ambient = static_cast<float>(v[0]);
    l.diffuse = static_cast<float>(v[1]);
    l.specular = static_cast<float>(v[2]);
    l.shininess = static_cast<float>(v[3]);
}

void lightOfText(const std::vector<std::string>& t, const std::string& what, VolumeOptions& o) {
    Lighting& l = o.style.lighting;
    if (t.back() == "headlight") {
        l.headlight = true;
        return;
    }
    const glm::dvec3 d = parseVec3(t.back(), what);
    if (!(glm::length(d) > 0.0))
        throw Error(fmt(what, ": the direction is zero; expected headlight or x,y,z"));
    l.headlight = false;
    l.direction = glm::vec3(glm::normalize(d));
}
void lightOfJson(const Json& light, const std::string& w, const std::string&, VolumeOptions& o) {
    Lighting& l = o.style.lighting;
    if (light.is_string() && light.get<std::string>() == "headlight") {
        l.headlight = true;
        return;
    }
    const glm::dvec3 d = vec3(light, w + " (\"headlight\" or [x, y, z])");
    if (!(glm::length(d) > 0.0))
        throw Error(fmt(w, ": the direction is zero; expected \"headlight\" or [x, y, z]"));
    l.headlight = false;
    l.direction = glm::vec3(glm::normalize(d));
}
Json lightJson(const VolumeOptions& o) {
    const Lighting& l = o.style.lighting;
    return l.headlight ? Json("headlight") : vec3Json(l.direction);
}

void gradientOpacityOfText(const std::vector<std::string>& t, const std::string& what,
                           VolumeOptions& o) {
    o.gradientOpacity = t.back();
    o.gradientOpacityJson.clear();
    o.gradientOpacityWhat = what;
    o.style.gradientOpacity = true;
}
void gradientOpacityOfJson(const Json& g, const std::string& w, const std::string& folder,
                           VolumeOptions& o) {
    if (g.is_boolean() && !g.get<bool>()) {
        // Off (the viewer's "none").
        o.gradientOpacity.clear();
        o.gradientOpacityJson.clear();
    } else if (g.is_string()) {
        const std::string spec = g.get<std::string>();
        const bool preset = isPresetName(spec);
        o.gradientOpacity = preset || spec[0] == '/' ? spec : folder + "/" + spec;
        o.gradientOpacityJson.clear();
        o.gradientOpacityWhat = w;
    } else if (g.is_object() || g.is_array()) {
        o.gradientOpacityJson = g.dump();
        o.gradientOpacityWhat = w;
        o.gradientOpacity.clear();
    } else {
        throw Error(
            fmt(w, ": expected \"ramp\", \"step\", a file name, {\"Points\": [...]} or false"));
    }
    o.style.gradientOpacity = !(g.is_boolean() && !g.get<bool>());
}
// A file path, a preset name, or an inline JSON object: what the options hold.
Json gradientOpacityJson(const VolumeOptions& o) {
    if (!o.style.gradientOpacity) return nullptr;
    if (!o.gradientOpacity.empty()) {
        const std::string& f = o.gradientOpacity;
        return isPresetName(f) ? f : absolutePath(f);
    }
    return Json::parse(o.gradientOpacityJson);
}
// The viewer's menu: the preset, "custom" for a table, false when off.
Json gradientOpacityState(const VolumeOptions& o) {
    if (!o.style.gradientOpacity) return false;
    return o.gradientOpacity == "ramp" || o.gradientOpacity == "step" ? o.gradientOpacity
                                                                      : "custom";
}

void cueRangeOfText(const std::vector<std::string>& t, const std::string& what, VolumeOptions& o) {
    const auto v = parseNumbers(t.back(), what, 2, "two numbers near,far");
    if (!(v[0] < v[1])) throw Error(fmt(what, " '", t.back(), "': expected near < far"));
    o.style.depthCue.near = static_cast<float>(v[0]);
    o.style.depthCue.far = static_cast<float>(v[1]);
    o.depthCueRangeGiven = true;
}
void cueRangeOfJson(const Json& j, const std::string& w, const std::string&, VolumeOptions& o) {
    const auto v = numbers(j, w, 2, "[near, far]");
    if (!(v[0] < v[1])) throw Error(fmt(w, ": expected [near, far], near < far"));
    o.style.depthCue.near = static_cast<float>(v[0]);
    o.style.depthCue.far = static_cast<float>(v[1]);
    o.depthCueRangeGiven = true;
}
Json cueRangeJson(const VolumeOptions& o) {
    if (!o.depthCueRangeGiven) return nullptr;
    return Json::array({o.style.depthCue.near, o.style.depthCue.far});
}

void hiddenOfText(const std::vector<std::string>&, const std::string&, VolumeOptions& o) {
    o.visible = false;
}
void visibleOfJson(const Json& j, const std::string& w, const std::string&, VolumeOptions& o) {
    o.visible = boolean(j, w);
}
Json visibleJson(const VolumeOptions& o) { return o.visible; }

void timeOfText(const std::vector<std::string>& t, const std::string& what, VolumeOptions& o) {
    const int step = parseInt(t.back(), what, "a step from 0");
    if (step < 0) throw Error(fmt(what, " ", step, ": expected a step from 0"));
    o.time = step;
}
void timeOfJson(const Json& j, const std::string& w, const std::string&, VolumeOptions& o) {
    o.time = integer(j, w);
    if (o.time < 0) throw Error(fmt(w, " ", o.time, ": expected a step from 0"));
}
Json timeJson(const VolumeOptions& o) { return o.time; }

void deriveOfText(const std::vector<std::string>& t, const std::string& what, VolumeOptions& o) {
    DerivedField field;
    if (!parseDerivedField(t.back(), &field))
        throw Error(fmt(what, " '", t.back(), "': expected one of ", derivedFieldNames()));
    o.derive = t.back();
}
void deriveOfJson(const Json& j, const std::string& w, const std::string&, VolumeOptions& o) {
    deriveOfText({string(j, w)}, w, o);
}
Json deriveJson(const VolumeOptions& o) { return o.derive.empty() ? Json() : Json(o.derive); }

void weightOfText(const std::vector<std::string>& t, const std::string& what, VolumeOptions& o) {
    const std::string& text = t.back();
    const auto colon = text.find(':');
    if (colon == std::string::npos || colon + 1 == text.size())
        throw Error(fmt(what, " '", text, "': expected VOLUME:FILE"));
    o.weightBy =
        parseInt(text.substr(0, colon), what, "VOLUME:FILE with VOLUME a number from 1") - 1;
    o.weightFile = text.substr(colon + 1);
}
void weightOfJson(const Json& wb, const std::string& w, const std::string& folder,
                  VolumeOptions& o) {
    checkKeys(wb, w, {"volume", "map"});
    if (!wb.contains("volume") || !wb.contains("map"))
        throw Error(fmt(w, ": expected {\"volume\": N (1-based), \"map\": FILE}"));
    o.weightBy = integer(wb["volume"], w + ".volume") - 1;
    o.weightFile = sceneRelative(folder, string(wb["map"], w + ".map"));
}
Json weightJson(const VolumeOptions& o) {
    if (o.weightBy < 0) return nullptr;
    return {{"volume", o.weightBy + 1}, {"map", absolutePath(o.weightFile)}};
}

// A label map: --label, or any of its fields, makes the volume one.
void labelOfText(const std::vector<std::string>&, const std::string&, VolumeOptions& o) {
    o.label = true;
}
void labelTableOfText(const std::vector<std::string>& t, const std::string&, VolumeOptions& o) {
    o.labelTable = t.back();
}
void labelTableOfJson(const Json& j, const std::string& w, const std::string& folder,
                      VolumeOptions& o) {
    o.labelTable = sceneRelative(folder, string(j, w));
}
Json labelTableJson(const VolumeOptions& o) {
    if (o.labelTable.empty()) return nullptr;
    return absolutePath(o.labelTable);
}
void labelHideOfText(const std::vector<std::string>& t, const std::string& what, VolumeOptions& o) {
    const std::string& text = t.back();
    o.labelHide.clear();
    std::size_t at = 0;
    while (at <= text.size()) {
        const std::size_t comma = std::min(text.find(',', at), text.size());
        o.labelHide.push_back(parseInt(text.substr(at, comma - at), what, "label values 1,2,3"));
        at = comma + 1;
    }
}
void labelHideOfJson(const Json& j, const std::string& w, const std::string&, VolumeOptions& o) {
    if (!j.is_array()) throw Error(fmt(w, ": expected a list of labels"));
    for (const Json& h : j) o.labelHide.push_back(integer(h, w));
}
Json labelHideJson(const VolumeOptions& o) { return o.labelHide; }
void labelOpacityOfText(const std::vector<std::string>& t, const std::string& what,
                        VolumeOptions& o) {
    o.labelOpacity = parseNumber(t.back(), what, "a number");
}
void labelOpacityOfJson(const Json& j, const std::string& w, const std::string&, VolumeOptions& o) {
    o.labelOpacity = number(j, w);
}
Json labelOpacityJson(const VolumeOptions& o) { return o.labelOpacity; }

// Temporal enhancement: --temporal, or any of its fields, turns it on.
void temporalOfText(const std::vector<std::string>&, const std::string&, VolumeOptions& o) {
    o.temporal = true;
}
void temporalColourOfText(const std::vector<std::string>& t, const std::string& what,
                          VolumeOptions& o) {
    o.temporalColour = colourOfText(t.back(), what);
}
void temporalColourOfJson(const Json& j, const std::string& w, const std::string&,
                          VolumeOptions& o) {
    o.temporalColour = colourOfJson(j, w);
}
Json temporalColourJson(const VolumeOptions& o) { return vec3Json(o.temporalColour); }
void temporalBandOfText(const std::vector<std::string>& t, const std::string& what,
                        VolumeOptions& o) {
    const auto b = parseNumbers(t.back(), what, 2, "lo,hi");
    if (!(b[0] >= 0 && b[0] < b[1]))
        throw Error(fmt(what, " '", t.back(), "': expected 0 <= lo < hi"));
    o.temporalBand = glm::dvec2(b[0], b[1]);
}
void temporalBandOfJson(const Json& j, const std::string& w, const std::string&, VolumeOptions& o) {
    const auto b = numbers(j, w, 2, "[lo, hi]");
    if (!(b[0] >= 0 && b[0] < b[1])) throw Error(fmt(w, ": expected [lo, hi] with 0 <= lo < hi"));
    o.temporalBand = glm::dvec2(b[0], b[1]);
}
Json temporalBandJson(const VolumeOptions& o) {
    if (!o.temporalBand) return nullptr;
    return Json::array({o.temporalBand->x, o.temporalBand->y});
}
void temporalOpacityOfText(const std::vector<std::string>& t, const std::string&,
                           VolumeOptions& o) {
    o.temporalOpacity = t.back();
}
void temporalOpacityOfJson(const Json& j, const std::string& w, const std::string& folder,
                           VolumeOptions& o) {
    o.temporalOpacity = sceneRelative(folder, string(j, w));
}
Json temporalOpacityJson(const VolumeOptions& o) {
    if (o.temporalOpacity.empty()) return nullptr;
    return absolutePath(o.temporalOpacity);
}
void rateMaxOfText(const std::vector<std::string>& t, const std::string& what, VolumeOptions& o) {
    const double r = parseNumber(t.back(), what, "a positive rate");
    if (!(r > 0)) throw Error(fmt(what, " ", r, ": expected a positive rate"));
    o.temporalRateMax = r;
}
void rateMaxOfJson(const Json& j, const std::string& w, const std::string&, VolumeOptions& o) {
    o.temporalRateMax = number(j, w);
    if (!(o.temporalRateMax > 0)) throw Error(fmt(w, ": expected a positive rate"));
}
Json rateMaxJson(const VolumeOptions& o) {
    if (!(o.temporalRateMax > 0.0)) return nullptr;
    return o.temporalRateMax;
}

// The style's rows (docs/styles.md), in the order of the scene's "style" object.
std::vector<VolumeParameter> styleRows() {
    using P = VolumeParameter;
    return {
        shown(
            custom("--projection", "style.projection", "composite (default), mip, minip or average",
                   projectionOfText, projectionOfJson, projectionJson),
            "projection"),
        shown(custom("--shading", "style.shading", "Shading: none (default), phong or gooch",
                     shadingOfText, shadingOfJson, shadingJson),
              "shading"),
        custom("--lighting", nullptr,
               "Blinn-Phong terms ambient,diffuse,specular,shininess (default 0.25,0.75,0.3,24)",
               lightingOfText, nullptr, nullptr),
        real(
            nullptr, "style.lighting.ambient", "",
            [](VolumeStyle& s) -> float& { return s.lighting.ambient; }, kAtLeastZero, "ambient"),
        real(
            nullptr, "style.lighting.diffuse", "",
            [](VolumeStyle& s) -> float& { return s.lighting.diffuse; }, kAtLeastZero, "diffuse"),
        real(
            nullptr, "style.lighting.specular", "",
            [](VolumeStyle& s) -> float& { return s.lighting.specular; }, kAtLeastZero, "specular"),
        real(
            nullptr, "style.lighting.shininess", "",
            [](VolumeStyle& s) -> float& { return s.lighting.shininess; }, kPositive, "shininess"),
        custom("--light", "style.lighting.light",
               "headlight (default: fixed to the camera) or a world direction x,y,z towards the "
               "light",
               lightOfText, lightOfJson, lightJson),
        colour(
            "--gooch-cool", "style.gooch.cool", "Gooch cool colour r,g,b (default 0,0,0.55)",
            [](VolumeStyle& s) -> glm::vec3& { return s.gooch.cool; }, "goochCool"),
        colour(
            "--gooch-warm", "style.gooch.warm", "Gooch warm colour r,g,b (default 0.3,0.3,0)",
            [](VolumeStyle& s) -> glm::vec3& { return s.gooch.warm; }, "goochWarm"),
        real(
            "--gooch-alpha", "style.gooch.alpha", "Gooch: share of the colour in the cool tone",
            [](VolumeStyle& s) -> float& { return s.gooch.alpha; }, kAtLeastZero, "goochAlpha"),
        real(
            "--gooch-beta", "style.gooch.beta", "Gooch: share of the colour in the warm tone",
            [](VolumeStyle& s) -> float& { return s.gooch.beta; }, kAtLeastZero, "goochBeta"),
        onOff(
            "--silhouettes", "style.silhouettes.enabled",
            "Darken where the surface turns from the view",
            [](VolumeStyle& s) -> bool& { return s.silhouettes.enabled; }, "silhouettes"),
        colour(
            "--silhouette-color", "style.silhouettes.color",
            "Silhouette colour r,g,b (default black)",
            [](VolumeStyle& s) -> glm::vec3& { return s.silhouettes.colour; }, "silColour"),
        real(
            "--silhouette-threshold", "style.silhouettes.threshold",
            "|n·V| below which silhouettes start, (0,1] (default 0.4)",
            [](VolumeStyle& s) -> float& { return s.silhouettes.threshold; }, kUnitOpen,
            "silThreshold"),
        real(
            "--silhouette-sharpness", "style.silhouettes.sharpness",
            "Silhouette edge sharpness (default 2)",
            [](VolumeStyle& s) -> float& { return s.silhouettes.sharpness; }, kPositive,
            "silSharpness"),
        real(
            "--silhouette-gradient", "style.silhouettes.gradient",
            "|gradient| where silhouettes are full (default: 10% of the TF range per voxel)",
            [](VolumeStyle& s) -> float& { return s.silhouettes.gradient; }, kGradient,
            "silGradient"),
        [] {
            P p = custom("--gradient-opacity", "style.gradient_opacity",
                         "Gradient-magnitude opacity: ramp, step, or a JSON file with Points",
                         gradientOpacityOfText, gradientOpacityOfJson, gradientOpacityJson);
            p.viewer = "gradient_opacity";
            p.viewerJson = gradientOpacityState;
            return p;
        }(),
        onOff(
            "--depth-cue", "style.depth_cue.enabled",
            "Colour and fade with the distance to the viewer",
            [](VolumeStyle& s) -> bool& { return s.depthCue.enabled; }, "depth_cue"),
        colour(
            "--depth-cue-near", "style.depth_cue.near_color",
            "Depth cue near colour r,g,b (1,0.95,0.85)",
            [](VolumeStyle& s) -> glm::vec3& { return s.depthCue.nearColour; }, "cueNear"),
        colour(
            "--depth-cue-far", "style.depth_cue.far_color",
            "Depth cue far colour r,g,b (0.45,0.55,0.85)",
            [](VolumeStyle& s) -> glm::vec3& { return s.depthCue.farColour; }, "cueFar"),
        custom("--depth-cue-range", "style.depth_cue.range",
               "Depth cue view-depth range near,far (default: the volume's depth)", cueRangeOfText,
               cueRangeOfJson, cueRangeJson),
        real(
            "--depth-cue-strength", "style.depth_cue.strength", "Depth cue strength in [0,1] (0.7)",
            [](VolumeStyle& s) -> float& { return s.depthCue.strength; }, kUnit, "cueStrength"),
        real(
            "--density", "style.density",
            "Optical density: a step's opacity as if the opacity unit distance were u/density "
            "(default 1; balances fused volumes)",
            [](VolumeStyle& s) -> float& { return s.density; }, kPositive, "density"),
        shown(repeatable(custom("--iso", "style.isosurfaces",
                                "Isosurface VALUE[:r,g,b,a] (repeatable, up to 4)", isosOfText,
                                isosOfJson, isosJson)),
              "isosurfaces"),
    };
}

// The volume's other rows: whether it is shown, its time step, weight map, label map and
// temporal enhancement.
std::vector<VolumeParameter> volumeRows() {
    return {
        flagOnly(custom("--hidden", nullptr, "Load the volume but do not draw it", hiddenOfText,
                        nullptr, nullptr)),
        custom(nullptr, "visible", "", nullptr, visibleOfJson, visibleJson),
        fixedInSession(custom("--derive", "derive",
                              "A vector field's scalar to draw: speed (the default), vorticity-x, "
                              "-y, -z, vorticity-magnitude, q-criterion, lambda2, divergence, "
                              "helicity (docs/flow.md)",
                              deriveOfText, deriveOfJson, deriveJson)),
        custom("--time", "time", "Time step of a series shown by the first frame (from 0)",
               timeOfText, timeOfJson, timeJson),
        custom("--weight-by", "weight_by",
               "Weight fusion: VOLUME:FILE, this volume's opacity times FILE's opacity map of "
               "volume VOLUME's value (VOLUME counts from 1)",
               weightOfText, weightOfJson, weightJson),
        flagOnly(custom("--label", nullptr,
                        "The volume is a label map (atlas): nearest sampling, a colour per label",
                        labelOfText, nullptr, nullptr)),
        custom("--label-table", "label.table",
               "Label colours: FreeSurfer/ITK-SNAP LUT text or JSON (default: generated)",
               labelTableOfText, labelTableOfJson, labelTableJson),
        custom("--label-hide", "label.hide", "Labels not drawn, e.g. 3,17,40", labelHideOfText,
               labelHideOfJson, labelHideJson),
        custom("--label-opacity", "label.opacity", "Scales every label's opacity (default 1)",
               labelOpacityOfText, labelOpacityOfJson, labelOpacityJson),
        flagOnly(custom("--temporal", nullptr,
                        "Temporal enhancement: colour (and opacity) by the rate of change |df/dt|",
                        temporalOfText, nullptr, nullptr)),
        fixedInSession(custom("--temporal-color", "temporal.color",
                              "Colour of fast change, r,g,b (default 1,0.15,0.1)",
                              temporalColourOfText, temporalColourOfJson, temporalColourJson)),
        fixedInSession(
            custom("--temporal-band", "temporal.band",
                   "Keep only rates in lo,hi (data units per step): slow features, or a rate",
                   temporalBandOfText, temporalBandOfJson, temporalBandJson)),
        fixedInSession(
            custom("--temporal-opacity", "temporal.opacity",
                   "Opacity factor over the rate: {\"Points\": [rate, factor, mid, sharp, ...]}",
                   temporalOpacityOfText, temporalOpacityOfJson, temporalOpacityJson)),
        fixedInSession(custom(
            "--temporal-rate-max", "temporal.rate_max",
            "Rate at which the colour is fully the temporal colour (default: a quarter of the "
            "data range)",
            rateMaxOfText, rateMaxOfJson, rateMaxJson)),
    };
}

std::vector<VolumeParameter> makeTable() {
    std::vector<VolumeParameter> rows = styleRows();
    for (VolumeParameter& p : strokeRows()) rows.push_back(p);
    for (VolumeParameter& p : volumeRows()) rows.push_back(p);
    return rows;
}

}  // namespace

const std::vector<VolumeParameter>& volumeParameters() {
    static const std::vector<VolumeParameter> table = makeTable();
    return table;
}

}  // namespace kdswap
