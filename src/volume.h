// Volume data as the renderer sees it: a regular grid of float values in data units (after
// any scl_slope/scl_inter), placed in world space as ITK places an image: the centre of voxel
// (i,j,k) is at origin + direction·((i,j,k)∘spacing), with `direction` the world direction of
// each index axis (unit columns; rotations, flips and shears) and `spacing` > 0 the voxel size
// along each. An axis-aligned grid (direction = identity) is VTK image data, and its box is
// [origin, origin + (dims−1)·spacing].
#pragma once

#include <cstddef>
#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "src/box.h"

namespace kdswap {

enum class ScalarType { U8, I8, U16, I16, U32, I32, F32, F64 };

// "u8", "i16", ... ; parseScalarType throws kdswap::Error naming `what` for anything else.
const char* scalarTypeName(ScalarType type);
ScalarType parseScalarType(const std::string& name, const std::string& what);
std::size_t scalarTypeSize(ScalarType type);

// What a reader knows from a header alone, before any voxel is read.
struct VolumeInfo {
    std::string path;    // file path, or the generator spec ("marschner-lobb:41")
    std::string format;  // "nifti", "nrrd", "raw", "generator"
    glm::ivec3 dims{0};
    glm::dvec3 spacing{1.0};
    glm::dvec3 origin{0.0};
    glm::dmat3 direction{1.0};
    ScalarType type = ScalarType::F32;
    int steps = 1;  // time steps stored in the file (a NIfTI fourth dimension), each dims voxels
    // Values a voxel holds: 1 (a scalar volume) or 3 (a vector field, x y z in world axes).
    int components = 1;

    Box3i indexBox() const { return {glm::ivec3(0), dims}; }
    bool axisAligned() const { return direction == glm::dmat3(1.0); }
    // The bounding box of the voxel centres (of the 8 corner voxels).
    Box3d worldBox() const;
    glm::dvec3 worldFromIndex(glm::dvec3 index) const {
        return origin + direction * (index * spacing);
    }
    glm::dmat4 worldFromIndexMatrix() const;
    glm::dvec3 indexFromWorld(glm::dvec3 world) const;
    long long voxelCount() const { return indexBox().voxelCount(); }
    // Bytes a voxel is stored in: every component's.
    long long voxelBytes() const {
        return static_cast<long long>(scalarTypeSize(type)) * components;
    }
};

// Sets origin, spacing and direction from an affine index-to-world matrix (the last row
// ignored). Throws kdswap::Error naming `what` when the matrix is not finite or singular:
// a grid whose axes do not span space (|det(direction)| < 1e-6) cannot be placed.
void setWorldFromIndex(VolumeInfo& info, const glm::dmat4& worldFromIndex, const std::string& what);

// Places the volume by a user's 4×4 world-from-file transform (the scene's "transform", a
// registration) on top of the placement its file gives: worldFromIndex ← transform ·
// worldFromIndex. Throws like setWorldFromIndex, and when the last row is not (0, 0, 0, 1).
void applyTransform(VolumeInfo& info, const glm::dmat4& worldFromFile, const std::string& what);

// The voxels of `box` (a sub-range of the volume's index box), x fastest, in data units; a
// vector field's `components` values of a voxel one after another.
struct VolumeRegion {
    Box3i box;
    std::vector<float> values;
    int components = 1;

    float at(glm::ivec3 globalIndex) const {
        const glm::ivec3 p = globalIndex - box.lo;
        const glm::ivec3 e = box.extent();
        return values[(static_cast<std::size_t>(p.z) * e.y + p.y) * e.x + p.x];
    }
    glm::dvec3 vectorAt(glm::ivec3 globalIndex) const {
        const glm::ivec3 p = globalIndex - box.lo;
        const glm::ivec3 e = box.extent();
        const float* v = &values[3 * ((static_cast<std::size_t>(p.z) * e.y + p.y) * e.x + p.x)];
        return {v[0], v[1], v[2]};
    }
};

}  // namespace kdswap
