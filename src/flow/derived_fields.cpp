// Derived scalars of vector fields and the source that renders them (see derived_fields.h).
#include "src/flow/derived_fields.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "src/io/volume_io.h"
#include "src/log.h"

namespace kdswap {
namespace {

struct FieldName {
    DerivedField field;
    const char* name;
};
constexpr FieldName kNames[] = {{DerivedField::Speed, "speed"},
                                {DerivedField::VorticityX, "vorticity-x"},
                                {DerivedField::VorticityY, "vorticity-y"},
                                {DerivedField::VorticityZ, "vorticity-z"},
                                {DerivedField::VorticityMagnitude, "vorticity-magnitude"},
                                {DerivedField::QCriterion, "q-criterion"},
                                {DerivedField::Lambda2, "lambda2"},
                                {DerivedField::Divergence, "divergence"},
                                {DerivedField::Helicity, "helicity"}};

// The eigenvalues of a symmetric 3×3 matrix, ascending (the trigonometric solution of its
// characteristic cubic; Smith 1961).
glm::dvec3 symmetricEigenvalues(const glm::dmat3& a) {
    const double p1 = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    const double q = (a[0][0] + a[1][1] + a[2][2]) / 3.0;
    if (p1 <= 1e-300) {
        glm::dvec3 e(a[0][0], a[1][1], a[2][2]);
        std::sort(&e[0], &e[0] + 3);
        return e;
    }
    const double p2 = (a[0][0] - q) * (a[0][0] - q) + (a[1][1] - q) * (a[1][1] - q) +
                      (a[2][2] - q) * (a[2][2] - q) + 2.0 * p1;
    const double p = std::sqrt(p2 / 6.0);
    const glm::dmat3 b = (1.0 / p) * (a - q * glm::dmat3(1.0));
    const double r = std::clamp(glm::determinant(b) / 2.0, -1.0, 1.0);
    const double phi = std::acos(r) / 3.0;
    constexpr double kThird = 2.0943951023931954923;  // 2π/3
    const double largest = q + 2.0 * p * std::cos(phi);
    const double smallest = q + 2.0 * p * std::cos(phi + kThird);
    return {smallest, 3.0 * q - largest - smallest, largest};
}

}  // namespace

const char* derivedFieldName(DerivedField field) {
    for (const FieldName& n : kNames)
        if (n.field == field) return n.name;
    return "?";
}

bool parseDerivedField(const std::string& name, DerivedField* field) {
    for (const FieldName& n : kNames)
        if (name == n.name) {
            *field = n.field;
            return true;
        }
    return false;
}

std::string derivedFieldNames() {
    std::string out;
    for (const FieldName& n : kNames) out += (out.empty() ? "" : ", ") + std::string(n.name);
    return out;
}

glm::dmat3 indexPerWorld(const VolumeInfo& info) {
    const glm::dmat3 worldFromIndex = info.direction * glm::dmat3(glm::dvec3(info.spacing.x, 0, 0),
                                                                  glm::dvec3(0, info.spacing.y, 0),
                                                                  glm::dvec3(0, 0, info.spacing.z));
    return glm::inverse(worldFromIndex);
}

glm::dmat3 velocityGradient(const VolumeRegion& vectors, glm::ivec3 voxel, glm::ivec3 dims,
                            const glm::dmat3& indexFromWorld) {
    // ∂v/∂index_a by central differences (one-sided on the grid's faces), then to world units:
    // world = origin + M·index, so ∂v/∂x = (∂v/∂index)·M⁻¹.
    glm::dmat3 perIndex(0.0);  // column a: ∂v/∂index_a
    for (int a = 0; a < 3; ++a) {
        glm::ivec3 lo = voxel, hi = voxel;
        if (voxel[a] > 0) --lo[a];
        if (voxel[a] + 1 < dims[a]) ++hi[a];
        if (hi[a] == lo[a]) continue;  // a grid one voxel thick: no change along a
        perIndex[a] = (vectors.vectorAt(hi) - vectors.vectorAt(lo)) / double(hi[a] - lo[a]);
    }
    return perIndex * indexFromWorld;
}

double derivedValue(DerivedField field, glm::dvec3 v, const glm::dmat3& j) {
    // j[c][r] = ∂v_r/∂x_c.
    const glm::dvec3 omega(j[1][2] - j[2][1], j[2][0] - j[0][2], j[0][1] - j[1][0]);
    const glm::dmat3 s = 0.5 * (j + glm::transpose(j));
    const glm::dmat3 w = 0.5 * (j - glm::transpose(j));
    const auto frobenius2 = [](const glm::dmat3& m) {
        double sum = 0.0;
        for (int c = 0; c < 3; ++c) sum += glm::dot(m[c], m[c]);
        return sum;
    };
    switch (field) {
        case DerivedField::Speed:
            return glm::length(v);
        case DerivedField::VorticityX:
            return omega.x;
        case DerivedField::VorticityY:
            return omega.y;
        case DerivedField::VorticityZ:
            return omega.z;
        case DerivedField::VorticityMagnitude:
            return glm::length(omega);
        case DerivedField::QCriterion:
            return 0.5 * (frobenius2(w) - frobenius2(s));
        case DerivedField::Lambda2:
            return symmetricEigenvalues(s * s + w * w).y;
        case DerivedField::Divergence:
            return j[0][0] + j[1][1] + j[2][2];
        case DerivedField::Helicity:
            return glm::dot(v, omega);
    }
    return 0.0;
}

std::vector<float> deriveField(DerivedField field, const VolumeRegion& vectors, const Box3i& box,
                               const VolumeInfo& info) {
    KDSWAP_CHECK_EQ(vectors.components, 3);
    std::vector<float> out;
    out.reserve(static_cast<std::size_t>(box.voxelCount()));
    const glm::dmat3 perWorld = indexPerWorld(info);
    for (int z = box.lo.z; z < box.hi.z; ++z)
        for (int y = box.lo.y; y < box.hi.y; ++y)
            for (int x = box.lo.x; x < box.hi.x; ++x) {
                const glm::ivec3 p(x, y, z);
                const glm::dvec3 v = vectors.vectorAt(p);
                const glm::dmat3 j = field == DerivedField::Speed
                                         ? glm::dmat3(0.0)
                                         : velocityGradient(vectors, p, info.dims, perWorld);
                const double value = derivedValue(field, v, j);
                out.push_back(std::isfinite(value) ? static_cast<float>(value)
                                                   : std::numeric_limits<float>::quiet_NaN());
            }
    return out;
}

namespace {

// A vector source seen as one of its derived scalars.
class DerivedSource final : public VolumeSource {
  public:
    DerivedSource(std::unique_ptr<VolumeSource> vectors, DerivedField field)
        : vectors_(std::move(vectors)), field_(field) {
        info_ = vectors_->info();
        info_.components = 1;
        info_.type = ScalarType::F32;
    }
    const VolumeInfo& info() const override { return info_; }
    long long bufferBytes() const override { return vectors_->bufferBytes(); }
    bool sequential() const override { return vectors_->sequential(); }
    VolumeRegion read(const Box3i& box) override { return readStep(box, 0); }
    VolumeRegion readStep(const Box3i& box, int step) override {
        const Box3i stencil =
            box.grown(field_ == DerivedField::Speed ? 0 : 1).intersect(vectors_->info().indexBox());
        const VolumeRegion vectors = vectors_->readStep(stencil, step);
        VolumeRegion region;
        region.box = box;
        region.values = deriveField(field_, vectors, box, vectors_->info());
        return region;
    }

  private:
    std::unique_ptr<VolumeSource> vectors_;
    DerivedField field_;
    VolumeInfo info_;
};

}  // namespace

std::unique_ptr<VolumeSource> openScalarVolume(const std::string& spec, const RawLayout* raw,
                                               const std::string& derive) {
    std::unique_ptr<VolumeSource> source = openVolume(spec, raw);
    if (source->info().components == 1) {
        if (!derive.empty())
            throw Error(fmt(spec, ": --derive ", derive,
                            ": the volume holds scalars; expected a vector field (3 components)"));
        return source;
    }
    DerivedField field = DerivedField::Speed;
    if (!derive.empty() && !parseDerivedField(derive, &field))
        throw Error(fmt(spec, ": --derive '", derive, "': expected one of ", derivedFieldNames()));
    return std::make_unique<DerivedSource>(std::move(source), field);
}

}  // namespace kdswap
