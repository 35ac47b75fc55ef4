// Gradient-magnitude opacity (ParaView's "gradient opacity"): a piecewise function of |∇f| that
// multiplies each sample's opacity, so homogeneous regions fade and boundaries stand out.
// Evaluated into a table of kTableSize entries over |∇f| ∈ [0, max] (linear between entries,
// clamped beyond), which travels with the frame like the transfer-function table.
#pragma once

#include <string>
#include <vector>

#include "src/transfer_function.h"

namespace kdswap {

struct GradientOpacity {
    static constexpr int kTableSize = 256;

    double max = 1.0;          // |∇f| of the last entry (data units per world unit)
    std::vector<float> table;  // entry i at |∇f| = i·max/(kTableSize − 1)

    // Linear between entries, clamped at the ends (what a 1D texture lookup returns).
    float lookup(double gradient) const;
};

// From ParaView-style opacity points over |∇f| ([g, opacity, midpoint, sharpness, ...], as
// vtkPiecewiseFunction), the table spanning the points' range from 0.
GradientOpacity makeGradientOpacity(const std::vector<OpacityPoint>& points);

// Refuses a negative |∇f| (one line: `what`, the field, what was expected).
void validateGradientPoints(const std::vector<OpacityPoint>& points, const std::string& what);

// `spec` is a shipped preset or a JSON file, given by `what` (the flag, or the scene file and
// field):
//  - "ramp": 0 at |∇f| = 0 rising linearly to 1 at `scale`; "step": 0 below scale/4, 1 above.
//    `scale` is 10% of the transfer function's range per smallest voxel spacing.
//  - a file holding {"Points": [g, opacity, midpoint, sharpness, ...]} (or a list whose first
//    object has "Points", as ParaView exports a preset's GradientOpacity), g in data units
//    per world unit.
// Throws kdswap::Error naming `what` (a bad preset) or the file (a bad file) and the field.
GradientOpacity readGradientOpacity(const std::string& spec, double scale, const std::string& what);

}  // namespace kdswap
