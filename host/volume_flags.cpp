// Per-volume command-line flags and the split of a command line by volume (see
// volume_flags.h).
#include "host/volume_flags.h"

#include <CLI/CLI.hpp>
#include <algorithm>

#include "host/options.h"
#include "host/parse_helpers.h"
#include "src/log.h"

namespace kdswap::host {
namespace {

// Flags that belong to the volume they follow, and whether each takes no value.
struct PerVolume {
    const char* name;
    bool takesValue;
};
const PerVolume kPerVolume[] = {
    {"--tf", true},
    {"--raw-dims", true},
    {"--raw-type", true},
    {"--raw-spacing", true},
    {"--raw-endian", true},
    {"--raw-skip", true},
    {"--label", false},
    {"--label-table", true},
    {"--label-hide", true},
    {"--label-opacity", true},
    {"--hidden", false},
    {"--weight-by", true},
    {"--time", true},
    {"--temporal", false},
    {"--temporal-color", true},
    {"--temporal-band", true},
    {"--temporal-opacity", true},
    {"--temporal-rate-max", true},
    {"--projection", true},
    {"--shading", true},
    {"--lighting", true},
    {"--light", true},
    {"--gooch-cool", true},
    {"--gooch-warm", true},
    {"--gooch-alpha", true},
    {"--gooch-beta", true},
    {"--silhouettes", false},
    {"--silhouette-color", true},
    {"--silhouette-threshold", true},
    {"--silhouette-sharpness", true},
    {"--silhouette-gradient", true},
    {"--gradient-opacity", true},
    {"--depth-cue", false},
    {"--depth-cue-near", true},
    {"--depth-cue-far", true},
    {"--depth-cue-range", true},
    {"--depth-cue-strength", true},
    {"--iso", true},
};

// The flag of word `w` ("--tf" or "--tf=mri"), or null when it is not per-volume.
const PerVolume* perVolume(const std::string& w) {
    const std::string name = w.substr(0, w.find('='));
    for (const PerVolume& f : kPerVolume)
        if (name == f.name) return &f;
    return nullptr;
}

bool isVolumeWord(const std::string& w) { return w == "--volume" || w.rfind("--volume=", 0) == 0; }

}  // namespace

VolumeFlags::VolumeFlags(CLI::App* app) {
    app->add_option("--tf", tf_,
                    "Transfer function: preset name (mri, ct, clear) or ParaView JSON");
    app->add_flag("--label", label_,
                  "The volume is a label map (atlas): nearest sampling, a colour per label");
    app->add_option("--label-table", labelTable_,
                    "Label colours: FreeSurfer/ITK-SNAP LUT text or JSON (default: generated)");
    app->add_option("--label-hide", labelHide_, "Labels not drawn, e.g. 3,17,40");
    app->add_option("--label-opacity", labelOpacity_, "Scales every label's opacity (default 1)");
    app->add_flag("--hidden", hidden_, "Load the volume but do not draw it");
    app->add_option("--weight-by", weightBy_,
                    "Weight fusion: VOLUME:FILE, this volume's opacity times FILE's opacity map "
                    "of volume VOLUME's value (VOLUME counts from 1)");
    app->add_option("--time", time_, "Time step of a series shown by the first frame (from 0)");
    app->add_flag("--temporal", temporal_,
                  "Temporal enhancement: colour (and opacity) by the rate of change |df/dt|");
    app->add_option("--temporal-color", temporalColour_,
                    "Colour of fast change, r,g,b (default 1,0.15,0.1)");
    app->add_option("--temporal-band", temporalBand_,
                    "Keep only rates in lo,hi (data units per step): slow features, or a rate");
    app->add_option("--temporal-opacity", temporalOpacity_,
                    "Opacity factor over the rate: {\"Points\": [rate, factor, mid, sharp, ...]}");
    app->add_option("--temporal-rate-max", temporalRateMax_,
                    "Rate at which the colour is fully the temporal colour (default: a quarter "
                    "of the data range)");
}

void VolumeFlags::apply(const CLI::App* app, VolumeOptions& v, const std::string& what) const {
    if (app->count("--tf")) {
        v.transferFunction = resolvePreset(tf_);
        v.transferFunctionJson.clear();
    }
    if (label_) v.label = true;
    if (app->count("--label-table")) v.labelTable = labelTable_, v.label = true;
    if (app->count("--label-hide")) {
        v.labelHide.clear();
        std::size_t at = 0;
        while (at <= labelHide_.size()) {
            const std::size_t comma = std::min(labelHide_.find(',', at), labelHide_.size());
            v.labelHide.push_back(parseInt(labelHide_.substr(at, comma - at), what + "--label-hide",
                                           "label values 1,2,3"));
            at = comma + 1;
        }
        v.label = true;
    }
    if (app->count("--label-opacity")) v.labelOpacity = labelOpacity_, v.label = true;
    if (hidden_) v.visible = false;
    if (app->count("--weight-by")) {
        const auto colon = weightBy_.find(':');
        if (colon == std::string::npos || colon + 1 == weightBy_.size())
            throw Error(fmt(what, "--weight-by '", weightBy_, "': expected VOLUME:FILE"));
        v.weightBy = parseInt(weightBy_.substr(0, colon), what + "--weight-by",
                              "VOLUME:FILE with VOLUME a number from 1") -
                     1;
        v.weightFile = weightBy_.substr(colon + 1);
    }
    if (app->count("--time")) {
        if (time_ < 0) throw Error(fmt(what, "--time ", time_, ": expected a step from 0"));
        v.time = time_;
    }
    if (temporal_) v.temporal = true;
    if (app->count("--temporal-color")) {
        const auto c = parseNumbers(temporalColour_, what + "--temporal-color", 3,
                                    "three numbers r,g,b in [0,1]");
        for (int k = 0; k < 3; ++k)
            if (!(c[k] >= 0 && c[k] <= 1))
                throw Error(fmt(what, "--temporal-color '", temporalColour_,
                                "': expected three numbers r,g,b in [0,1]"));
        v.temporalColour = glm::vec3(c[0], c[1], c[2]);
        v.temporal = true;
    }
    if (app->count("--temporal-band")) {
        const auto b = parseNumbers(temporalBand_, what + "--temporal-band", 2, "lo,hi");
        if (!(b[0] >= 0 && b[0] < b[1]))
            throw Error(fmt(what, "--temporal-band '", temporalBand_, "': expected 0 <= lo < hi"));
        v.temporalBand = glm::dvec2(b[0], b[1]);
        v.temporal = true;
    }
    if (app->count("--temporal-opacity")) v.temporalOpacity = temporalOpacity_, v.temporal = true;
    if (app->count("--temporal-rate-max")) {
        if (!(temporalRateMax_ > 0))
            throw Error(
                fmt(what, "--temporal-rate-max ", temporalRateMax_, ": expected a positive rate"));
        v.temporalRateMax = temporalRateMax_;
        v.temporal = true;
    }
}

RawFlags::RawFlags(CLI::App* app) {
    app->add_option("--raw-dims", dims, "Raw file dims X,Y,Z");
    app->add_option("--raw-type", type, "Raw voxel type: u8 i8 u16 i16 u32 i32 f32 f64");
    app->add_option("--raw-spacing", spacing, "Raw voxel spacing sx,sy,sz");
    app->add_option("--raw-endian", endian, "Raw byte order: little or big");
    app->add_option("--raw-skip", skip, "Raw header bytes to skip");
}

bool RawFlags::apply(const CLI::App* app, RawLayout& layout) const {
    if (!app->count("--raw-dims")) {
        for (const char* f : {"--raw-type", "--raw-spacing", "--raw-endian", "--raw-skip"})
            if (app->count(f)) throw Error(fmt(f, ": needs --raw-dims too"));
        return false;
    }
    const auto d = parseNumbers(dims, "--raw-dims", 3, "three integers X,Y,Z");
    layout.dims = glm::ivec3(d[0], d[1], d[2]);
    if (glm::dvec3(layout.dims) != glm::dvec3(d[0], d[1], d[2]))
        throw Error(fmt("--raw-dims '", dims, "': expected three integers X,Y,Z"));
    layout.type = parseScalarType(type, "--raw-type");
    layout.spacing = parseVec3(spacing, "--raw-spacing");
    if (endian != "little" && endian != "big")
        throw Error(fmt("--raw-endian '", endian, "': expected 'little' or 'big'"));
    layout.bigEndian = endian == "big";
    if (skip < 0) throw Error(fmt("--raw-skip ", skip, ": expected bytes ≥ 0"));
    layout.skipBytes = skip;
    return true;
}

std::vector<std::vector<std::string>> splitVolumes(const std::vector<std::string>& args) {
    std::vector<std::vector<std::string>> out(1);
    int volumes = 0;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& w = args[i];
        if (isVolumeWord(w)) {
            if (++volumes >= 2) out.emplace_back();
            out.back().push_back(w);
            if (w == "--volume" && i + 1 < args.size()) out.back().push_back(args[++i]);
            continue;
        }
        const PerVolume* f = volumes >= 2 ? perVolume(w) : nullptr;
        if (!f) {
            out.front().push_back(w);
            continue;
        }
        out.back().push_back(w);
        if (f->takesValue && w.find('=') == std::string::npos && i + 1 < args.size())
            out.back().push_back(args[++i]);
    }
    return out;
}

}  // namespace kdswap::host
