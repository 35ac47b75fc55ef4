// Placement of a volume's grid in world space (see volume.h).
#include "src/volume.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "src/log.h"

namespace kdswap {

Box3d VolumeInfo::worldBox() const {
    const glm::dvec3 hi(dims - 1);
    Box3d box{glm::dvec3(std::numeric_limits<double>::infinity()),
              glm::dvec3(-std::numeric_limits<double>::infinity())};
    for (int c = 0; c < 8; ++c) {
        const glm::dvec3 corner(c & 1 ? hi.x : 0.0, c & 2 ? hi.y : 0.0, c & 4 ? hi.z : 0.0);
        const glm::dvec3 w = worldFromIndex(corner);
        box.lo = glm::min(box.lo, w);
        box.hi = glm::max(box.hi, w);
    }
    return box;
}

glm::dmat4 VolumeInfo::worldFromIndexMatrix() const {
    glm::dmat4 m(1.0);
    for (int j = 0; j < 3; ++j) m[j] = glm::dvec4(direction[j] * spacing[j], 0.0);
    m[3] = glm::dvec4(origin, 1.0);
    return m;
}

glm::dvec3 VolumeInfo::indexFromWorld(glm::dvec3 world) const {
    return (glm::inverse(direction) * (world - origin)) / spacing;
}

void setWorldFromIndex(VolumeInfo& info, const glm::dmat4& m, const std::string& what) {
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 3; ++r)
            if (!std::isfinite(m[c][r]))
                throw Error(fmt(what, ": expected finite values in the index-to-world matrix"));
    glm::dvec3 spacing;
    glm::dmat3 direction;
    for (int j = 0; j < 3; ++j) {
        const glm::dvec3 column(m[j]);
        spacing[j] = glm::length(column);
        if (!(spacing[j] > 0.0))
            throw Error(fmt(what, ": index axis ", j,
                            " has zero length: expected an invertible index-to-world matrix"));
        direction[j] = column / spacing[j];
    }
    const double det = glm::determinant(direction);
    if (!(std::fabs(det) >= 1e-6))
        throw Error(fmt(what, ": singular index-to-world matrix (determinant ", det,
                        " of its unit axes): expected an invertible transform"));
    // Round-off from float headers (a cosine of 1 − 1e-8) is not a rotation.
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) {
            double& v = direction[c][r];
            if (std::fabs(v) < 1e-6) v = 0.0;
            if (std::fabs(std::fabs(v) - 1.0) < 1e-6) v = v > 0 ? 1.0 : -1.0;
        }
    info.spacing = spacing;
    info.direction = direction;
    info.origin = glm::dvec3(m[3]);
}

void applyTransform(VolumeInfo& info, const glm::dmat4& worldFromFile, const std::string& what) {
    if (glm::dvec4(worldFromFile[0][3], worldFromFile[1][3], worldFromFile[2][3],
                   worldFromFile[3][3]) != glm::dvec4(0.0, 0.0, 0.0, 1.0))
        throw Error(fmt(what, ": expected an affine transform, last row 0 0 0 1"));
    setWorldFromIndex(info, worldFromFile * info.worldFromIndexMatrix(), what);
}

}  // namespace kdswap
