// Per-volume command-line flags and the split of a command line by volume (see
// volume_flags.h).
#include "host/volume_flags.h"

#include <CLI/CLI.hpp>
#include <algorithm>

#include "host/options.h"
#include "src/log.h"
#include "src/parse.h"
#include "src/volume_parameters.h"

namespace kdswap::host {
namespace {

// Whether word `w` ("--tf" or "--tf=mri") is a flag of the volume it follows, and whether it
// takes a value: the table's rows, and what the volume is (its transfer function, its raw
// layout).
bool perVolume(const std::string& w, bool* takesValue) {
    if (const VolumeParameter* p = volumeParameterOfFlag(w)) {
        *takesValue = p->takesValue;
        return true;
    }
    const std::string name = w.substr(0, w.find('='));
    *takesValue = true;
    for (const char* f : {"--tf", "--raw-dims", "--raw-type", "--raw-spacing", "--raw-endian",
                          "--raw-skip", "--raw-components"})
        if (name == f) return true;
    return false;
}

bool isVolumeWord(const std::string& w) { return w == "--volume" || w.rfind("--volume=", 0) == 0; }

}  // namespace

VolumeFlags::VolumeFlags(CLI::App* app) {
    app->add_option("--tf", tf_,
                    "Transfer function: preset name (mri, ct, clear) or ParaView JSON");
    const auto& rows = volumeParameters();
    text_.resize(rows.size());
    texts_.resize(rows.size());
    given_ = std::make_unique<bool[]>(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const VolumeParameter& p = rows[i];
        if (!p.flag) continue;
        if (!p.takesValue)
            app->add_flag(p.flag, given_[i], p.help);
        else if (p.repeatable)
            app->add_option(p.flag, texts_[i], p.help);
        else
            app->add_option(p.flag, text_[i], p.help);
    }
}

void VolumeFlags::apply(const CLI::App* app, VolumeOptions& v, const std::string& what) const {
    if (app->count("--tf")) {
        v.transferFunction = resolvePreset(tf_);
        v.transferFunctionJson.clear();
    }
    const auto& rows = volumeParameters();
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const VolumeParameter& p = rows[i];
        if (!p.flag || !app->count(p.flag)) continue;
        if (!p.takesValue)
            applyParameterText(p, {}, what, v);
        else if (p.repeatable)
            applyParameterText(p, texts_[i], what, v);
        else
            applyParameterText(p, {text_[i]}, what, v);
    }
}

RawFlags::RawFlags(CLI::App* app) {
    app->add_option("--raw-dims", dims, "Raw file dims X,Y,Z");
    app->add_option("--raw-type", type, "Raw voxel type: u8 i8 u16 i16 u32 i32 f32 f64");
    app->add_option("--raw-spacing", spacing, "Raw voxel spacing sx,sy,sz");
    app->add_option("--raw-endian", endian, "Raw byte order: little or big");
    app->add_option("--raw-skip", skip, "Raw header bytes to skip");
    app->add_option("--raw-components", components,
                    "Raw values a voxel: 1, or 3 for a vector field (x y z of a voxel together)");
}

bool RawFlags::apply(const CLI::App* app, RawLayout& layout) const {
    if (!app->count("--raw-dims")) {
        for (const char* f :
             {"--raw-type", "--raw-spacing", "--raw-endian", "--raw-skip", "--raw-components"})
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
    if (components != 1 && components != 3)
        throw Error(fmt("--raw-components ", components, ": expected 1 or 3"));
    layout.components = components;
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
        bool takesValue = false;
        if (volumes < 2 || !perVolume(w, &takesValue)) {
            out.front().push_back(w);
            continue;
        }
        out.back().push_back(w);
        if (takesValue && w.find('=') == std::string::npos && i + 1 < args.size())
            out.back().push_back(args[++i]);
    }
    return out;
}

}  // namespace kdswap::host
