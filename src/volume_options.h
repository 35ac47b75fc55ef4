// What the user asked for of one volume: its file, how it is read and placed, its transfer
// function and maps, its style, and its time series. Plain data: host/ fills it from the
// command line and the scene file through the parameter table (src/volume_parameters.h).
#pragma once

#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <vector>

#include "src/io/volume_io.h"
#include "src/render_style.h"

namespace kdswap {

// One volume of the scene and how it is drawn: an entry of host::RenderOptions::volumes, from
// `--volume` (repeated for several) and the scene's "volume" or "volumes".
struct VolumeOptions {
    std::string volume;  // file path or generator spec
    std::string derive;  // a vector field's scalar drawn (src/flow/derived_fields.h; "": speed)
    std::optional<RawLayout> raw;         // layout of a headerless raw file
    std::optional<glm::dmat4> transform;  // scene "transform": world from the file's world
    std::string transferFunction;         // preset name, file path, or empty (grey ramp)
    std::string transferFunctionJson;     // inline preset from the scene file
    std::string transferFunctionWhat;     // where the inline preset came from, for messages
    VolumeStyle style;
    // Gradient opacity: a preset name or a file (`gradientOpacity`), or inline points from the
    // scene (`gradientOpacityJson`), given by `gradientOpacityWhat` (the flag, or the scene file
    // and field); style.gradientOpacity says
    // whether either is set. Evaluated on the host once the transfer function's range is known.
    std::string gradientOpacity;
    std::string gradientOpacityJson;
    std::string gradientOpacityWhat;
    bool depthCueRangeGiven = false;  // style.depthCue.near/far came from the user
    bool visible = true;              // --hidden, scene "visible"
    // A label map (--label): nearest sampling and a categorical table (src/label_table.h)
    // from `labelTable`, or distinct generated colours when it is empty; `labelHide` lists
    // labels not drawn, `labelOpacity` scales every label's opacity.
    bool label = false;
    std::string labelTable;
    std::vector<int> labelHide;
    double labelOpacity = 1.0;
    // Weight fusion (--weight-by VOLUME:FILE): this volume's opacity times the opacity map in
    // `weightFile` of volume `weightBy`'s value (0-based here; the flag counts from 1).
    int weightBy = -1;
    std::string weightFile;
    // A time series (src/volume_series.h): the scene's "series" files, else `volume` names
    // them (a pattern such as t%03d.nii.gz, or a NIfTI file's fourth dimension). `time`: the
    // step of the first frame (--time).
    std::vector<std::string> series;
    int time = 0;
    // Temporal enhancement (docs/fusion.md#time-series): |∂f/∂t| (data units per step) at each
    // sample mixes the colour towards `temporalColour` by a ramp over [0, rate max], and
    // scales the opacity by the map in `temporalOpacity`, or keeps only the band
    // `temporalBand`; rate max: `temporalRateMax`, or a quarter of the data range.
    bool temporal = false;
    glm::vec3 temporalColour{1.0f, 0.15f, 0.1f};
    std::optional<glm::dvec2> temporalBand;
    std::string temporalOpacity;
    double temporalRateMax = 0.0;
};

}  // namespace kdswap
