// The strokes' rows of the volume parameter table (docs/flow.md#strokes): their seeds, length,
// width, opacity, colour and texture, all live (new seeds or a new length trace the strokes
// again on the render ranks).
#include <nlohmann/json.hpp>

#include "src/flow/derived_fields.h"
#include "src/flow/seeds.h"
#include "src/log.h"
#include "src/parse.h"
#include "src/volume_parameter_factories.h"

namespace kdswap::rows {
namespace {

void strokesOfText(const std::vector<std::string>& t, const std::string& what, VolumeOptions& o) {
    const SeedSpec seeds = parseSeeds(t.back());
    if (seeds.kind != SeedSpec::Kind::Density || seeds.density > 1000000)
        throw Error(fmt(what, " '", t.back(), "': expected density:N[:FIELD] with N up to 10^6"));
    o.style.strokes.count = static_cast<int>(seeds.density);
    o.style.strokes.seedField = static_cast<int>(seeds.field);
}
void strokesOfJson(const Json& j, const std::string& w, const std::string&, VolumeOptions& o) {
    if (j.is_boolean() && !j.get<bool>()) {  // false: no strokes
        o.style.strokes.count = 0;
        return;
    }
    strokesOfText({string(j, w)}, w, o);
}
Json strokesJson(const VolumeOptions& o) {
    const Strokes& s = o.style.strokes;
    if (s.count <= 0) return nullptr;
    return fmt("density:", s.count, ":", derivedFieldName(static_cast<DerivedField>(s.seedField)));
}
void strokeColourOfText(const std::vector<std::string>& t, const std::string& what,
                        VolumeOptions& o) {
    Strokes& s = o.style.strokes;
    const std::string& v = t.back();
    if (v == "pencil") {
        s.colourMode = StrokeColour::Pencil;
    } else if (v == "speed") {
        s.colourMode = StrokeColour::Speed;
    } else if (v == "direction") {
        s.colourMode = StrokeColour::Direction;
    } else {
        if (v.find(',') == std::string::npos)
            throw Error(fmt(what, " '", v, "': expected pencil, speed, direction or r,g,b"));
        s.colour = colourOfText(v, what);
        s.colourMode = StrokeColour::Fixed;
    }
}
void strokeColourOfJson(const Json& j, const std::string& w, const std::string&, VolumeOptions& o) {
    if (j.is_array()) {
        o.style.strokes.colour = colourOfJson(j, w);
        o.style.strokes.colourMode = StrokeColour::Fixed;
        return;
    }
    strokeColourOfText({string(j, w)}, w, o);
}
Json strokeColourJson(const VolumeOptions& o) {
    const Strokes& s = o.style.strokes;
    switch (s.colourMode) {
        case StrokeColour::Pencil:
            return "pencil";
        case StrokeColour::Speed:
            return "speed";
        case StrokeColour::Direction:
            return "direction";
        case StrokeColour::Fixed:
            break;
    }
    return Json::array({s.colour.r, s.colour.g, s.colour.b});
}
void strokeStyleOfText(const std::vector<std::string>& t, const std::string& what,
                       VolumeOptions& o) {
    if (t.back() != "pencil" && t.back() != "plain")
        throw Error(fmt(what, " '", t.back(), "': expected pencil or plain"));
    o.style.strokes.pencil = t.back() == "pencil";
}
void strokeStyleOfJson(const Json& j, const std::string& w, const std::string&, VolumeOptions& o) {
    strokeStyleOfText({string(j, w)}, w, o);
}
Json strokeStyleJson(const VolumeOptions& o) { return o.style.strokes.pencil ? "pencil" : "plain"; }

}  // namespace

std::vector<VolumeParameter> strokeRows() {
    return {
        shown(custom("--strokes", "strokes.seeds",
                     "Strokes of a vector field over the volume: density:N[:FIELD], about N "
                     "strokes seeded by |FIELD| (speed by default; docs/flow.md#strokes)",
                     strokesOfText, strokesOfJson, strokesJson),
              "stroke_seeds"),
        shown(real(
                  "--stroke-length", "strokes.length",
                  "A stroke's length in world units, half each way from its seed (default 16 "
                  "voxels): short strokes show direction, long ones structure",
                  [](VolumeStyle& s) -> float& { return s.strokes.length; }, kAtLeastZero, nullptr),
              "stroke_length"),
        shown(real(
                  "--stroke-width", "strokes.width", "A stroke's width at its head in pixels (2)",
                  [](VolumeStyle& s) -> float& { return s.strokes.width; }, kPositive, nullptr),
              "stroke_width"),
        shown(real(
                  "--stroke-opacity", "strokes.opacity",
                  "A stroke's opacity at its head, fading to its tail (0.85)",
                  [](VolumeStyle& s) -> float& { return s.strokes.opacity; }, kUnit, nullptr),
              "stroke_opacity"),
        shown(custom("--stroke-color", "strokes.color",
                     "Stroke colour: pencil (grey, the default), speed, direction or r,g,b",
                     strokeColourOfText, strokeColourOfJson, strokeColourJson),
              "stroke_color"),
        shown(custom("--stroke-style", "strokes.style",
                     "pencil (a grain texture, the default) or plain", strokeStyleOfText,
                     strokeStyleOfJson, strokeStyleJson),
              "stroke_style"),
    };
}

}  // namespace kdswap::rows
