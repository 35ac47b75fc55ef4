// Scalars derived from a vector field, per voxel, from the velocity gradient J = ∂v/∂x (central
// differences inside the grid, one-sided on its faces, in world units through the grid's
// placement). Each is rendered like any scalar volume (`--volume flow.vti --derive
// vorticity-magnitude`): a derived source reads its box of vectors grown by one voxel, so a
// render rank's ghosts cover the stencil and every rank computes the voxels it shares exactly as
// one rank would.
//
//   speed               |v|
//   vorticity-x|y|z     a component of ω = ∇ × v
//   vorticity-magnitude |ω|
//   q-criterion         Q = ½(‖Ω‖² − ‖S‖²), S and Ω the symmetric and antisymmetric parts of J
//                       (vortices where Q > 0; Hunt, Wray and Moin 1988)
//   lambda2             the middle eigenvalue of S² + Ω² (vortex cores where λ2 < 0; Jeong and
//                       Hussain 1995)
//   divergence          ∇·v = trace J
//   helicity            v·ω
#pragma once

#include <memory>
#include <string>

#include "src/volume.h"

namespace kdswap {

class VolumeSource;
struct RawLayout;

enum class DerivedField {
    Speed,
    VorticityX,
    VorticityY,
    VorticityZ,
    VorticityMagnitude,
    QCriterion,
    Lambda2,
    Divergence,
    Helicity,
};

// The spelling of a field ("vorticity-magnitude"), and back: false for an unknown name.
const char* derivedFieldName(DerivedField field);
bool parseDerivedField(const std::string& name, DerivedField* field);
// "speed, vorticity-x, ..." for messages and help.
std::string derivedFieldNames();

// The field at the voxels of `box` (x fastest). `vectors` (components 3) must cover `box` grown
// by one voxel and clamped to the grid of `info` (whose placement turns index steps into world
// units); non-finite vectors give NaN where they enter.
std::vector<float> deriveField(DerivedField field, const VolumeRegion& vectors, const Box3i& box,
                               const VolumeInfo& info);
// The velocity gradient J[i][j] = ∂v_i/∂x_j at grid voxel `voxel` (world units), as deriveField
// computes it; `vectors` must hold the voxel and its neighbours inside the grid of `dims`, and
// `indexFromWorld` is the inverse of the grid's linear world-from-index part (indexPerWorld).
glm::dmat3 velocityGradient(const VolumeRegion& vectors, glm::ivec3 voxel, glm::ivec3 dims,
                            const glm::dmat3& indexFromWorld);
glm::dmat3 indexPerWorld(const VolumeInfo& info);
// The field's value from a vector and its gradient (glm's column-major: J[j][i] = ∂v_i/∂x_j).
double derivedValue(DerivedField field, glm::dvec3 v, const glm::dmat3& gradient);

// A scalar volume from `spec`: the file's scalars, or the field `derive` names of a vector file
// ("" for a vector file: speed, the magnitude). Throws kdswap::Error naming the file when the
// name is unknown or `derive` is given for a scalar volume.
std::unique_ptr<VolumeSource> openScalarVolume(const std::string& spec, const RawLayout* raw,
                                               const std::string& derive);

}  // namespace kdswap
