// Where streamlines start. An explicit set (a line, a grid, a plane, a list of points) is the
// same list on every rank, and each rank keeps the seeds it owns; density seeding (the
// feature-enhancement paper's rule: the density of lines proportional to a field's magnitude)
// draws the seeds of each voxel from the voxel's own weight, its own hash and the global total,
// so the seeds do not depend on how many ranks share the grid.
//
//   line:X0,Y0,Z0,X1,Y1,Z1,N   N seeds from (X0,Y0,Z0) to (X1,Y1,Z1), both ends included
//   grid:NX,NY,NZ              the centres of an NX×NY×NZ grid of cells over the domain
//   plane:AXIS=V,NU,NV         an NU×NV grid of cell centres on the plane AXIS = V (x, y or z)
//   point:X,Y,Z                one seed
//   points:FILE                a text file of seeds, "x y z" a line ('#' starts a comment)
//   density:N[:FIELD]          about N seeds, each voxel's share ∝ |FIELD| there (a derived
//                              field, src/flow/derived_fields.h; speed by default)
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "src/box.h"
#include "src/flow/derived_fields.h"

namespace kdswap {

struct SeedSpec {
    enum class Kind { Line, Grid, Plane, Point, Points, Density };
    Kind kind = Kind::Line;
    glm::dvec3 a{0.0}, b{0.0};  // line ends; plane: a[axis] the plane's position; point
    glm::ivec3 counts{1};       // line: x; grid: x y z; plane: u v
    int axis = 2;               // plane
    std::string file;           // points
    long long density = 0;      // density: N
    DerivedField field = DerivedField::Speed;
    std::string text;  // as given, for messages
};

// Parses `text` (what --seeds took). Throws kdswap::Error naming --seeds and what was expected.
SeedSpec parseSeeds(const std::string& text);

// The seeds of an explicit spec (not density), in world coordinates, in order; `domain` is the
// grid's world box. Throws kdswap::Error for an unreadable or malformed points file.
std::vector<glm::dvec3> explicitSeeds(const SeedSpec& spec, const Box3d& domain);

struct Seed {
    std::uint64_t key = 0;  // the output order: voxel index·64 + the voxel's seed
    glm::dvec3 index{0.0};  // where, in index space
};

// Quantized weights (exact integer sums, so the total is the same for any rank count).
constexpr double kWeightScale = 1 << 20;
long long quantizedWeight(double magnitude, double largest);

// The density seeds of the voxels of `owned` (a brick of a grid of `dims`), `weights` their
// |FIELD| (x fastest), `largest` the largest over the grid and `total` the sum of the quantized
// weights over the grid. A voxel gets ⌊N·q/total + u⌋ seeds (u its hash in [0, 1), at most 64),
// each uniformly in its cell (clamped to the grid).
std::vector<Seed> densitySeeds(long long n, const std::vector<double>& weights, const Box3i& owned,
                               glm::ivec3 dims, double largest, long long total,
                               std::uint64_t random);

}  // namespace kdswap
