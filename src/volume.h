// Volume data as the renderer sees it: a regular grid of float values in data units (after
// any scl_slope/scl_inter). World coordinates follow VTK image data: the centre of voxel
// (i,j,k) is at origin + (i,j,k)·spacing, and the volume's box is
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
    ScalarType type = ScalarType::F32;

    Box3i indexBox() const { return {glm::ivec3(0), dims}; }
    Box3d worldBox() const { return {origin, origin + glm::dvec3(dims - 1) * spacing}; }
    glm::dvec3 worldFromIndex(glm::dvec3 index) const { return origin + index * spacing; }
    long long voxelCount() const { return indexBox().voxelCount(); }
};

// The voxels of `box` (a sub-range of the volume's index box), x fastest, in data units.
struct VolumeRegion {
    Box3i box;
    std::vector<float> values;

    float at(glm::ivec3 globalIndex) const {
        const glm::ivec3 p = globalIndex - box.lo;
        const glm::ivec3 e = box.extent();
        return values[(static_cast<std::size_t>(p.z) * e.y + p.y) * e.x + p.x];
    }
};

}  // namespace kdswap
