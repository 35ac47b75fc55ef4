// The vector fields with known answers and their generator source (see vector_fields.h).
#include <cmath>

#include "src/flow/vector_fields.h"
#include "src/io/volume_io_detail.h"
#include "src/log.h"

namespace kdswap {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

glm::dvec3 rotationField(glm::dvec3 p) { return {-p.y, p.x, 0.0}; }

glm::dvec3 helixField(glm::dvec3 p) { return {-p.y, p.x, 0.2}; }

glm::dvec3 abcField(glm::dvec3 p) {
    const double a = std::sqrt(3.0), b = std::sqrt(2.0), c = 1.0;
    const glm::dvec3 q = kPi * p;
    return {a * std::sin(q.z) + c * std::cos(q.y), b * std::sin(q.x) + a * std::cos(q.z),
            c * std::sin(q.y) + b * std::cos(q.x)};
}

glm::dvec3 taylorGreenField(glm::dvec3 p) {
    const glm::dvec3 q = kPi * p;
    return {std::sin(q.x) * std::cos(q.y) * std::cos(q.z),
            -std::cos(q.x) * std::sin(q.y) * std::cos(q.z), 0.0};
}

glm::dvec3 shearField(glm::dvec3 p) { return {0.0, 0.5 * (p.x + 1.0), 0.0}; }

glm::dvec3 wakeField(glm::dvec3 p) {
    const double rc = 0.06 * std::sqrt(2.0 + p.x);
    glm::dvec3 v(0.0);
    for (const double side : {-1.0, 1.0}) {
        // The vortex at y = 0.35·side turns with circulation −side (they sink together).
        const double dy = p.y - 0.35 * side, dz = p.z;
        const double r2 = dy * dy + dz * dz;
        const double core = std::exp(-r2 / (rc * rc));
        const double vt = r2 > 0.0 ? -side / (2.0 * kPi * r2) * (1.0 - core) : 0.0;
        v += glm::dvec3(0.3 * core, -vt * dz, vt * dy);
    }
    return v;
}

glm::dvec3 doubleGyreField(glm::dvec3 p, double t) {
    // ψ = A sin(π f(x,t)) sin(πy), f = a x² + (1 − 2a) x, a = ε sin ωt; u = −∂ψ/∂y, v = ∂ψ/∂x.
    constexpr double amplitude = 0.1, epsilon = 0.25, omega = 2.0 * kPi / 10.0;
    const double a = epsilon * std::sin(omega * t);
    const double b = 1.0 - 2.0 * a;
    const double f = a * p.x * p.x + b * p.x;
    const double dfdx = 2.0 * a * p.x + b;
    return {-kPi * amplitude * std::sin(kPi * f) * std::cos(kPi * p.y),
            kPi * amplitude * std::cos(kPi * f) * std::sin(kPi * p.y) * dfdx, 0.0};
}

namespace detail {
namespace {

// Samples a field at the voxel centres, as float32 vectors; step s at time s.
class VectorGeneratorSource final : public VolumeSource {
  public:
    VectorGeneratorSource(VolumeInfo info, glm::dvec3 (*field)(glm::dvec3),
                          glm::dvec3 (*timeField)(glm::dvec3, double))
        : info_(std::move(info)), field_(field), timeField_(timeField) {}
    const VolumeInfo& info() const override { return info_; }
    VolumeRegion read(const Box3i& box) override { return readStep(box, 0); }
    VolumeRegion readStep(const Box3i& box, int step) override {
        checkRegion(info_, box);
        KDSWAP_CHECK(step >= 0 && step < info_.steps);
        VolumeRegion region;
        region.box = box;
        region.components = 3;
        region.values.reserve(static_cast<std::size_t>(3 * box.voxelCount()));
        for (int z = box.lo.z; z < box.hi.z; ++z)
            for (int y = box.lo.y; y < box.hi.y; ++y)
                for (int x = box.lo.x; x < box.hi.x; ++x) {
                    const glm::dvec3 p = info_.worldFromIndex(glm::dvec3(x, y, z));
                    const glm::dvec3 v = timeField_ ? timeField_(p, step) : field_(p);
                    for (int c = 0; c < 3; ++c) region.values.push_back(static_cast<float>(v[c]));
                }
        return region;
    }

  private:
    VolumeInfo info_;
    glm::dvec3 (*field_)(glm::dvec3);
    glm::dvec3 (*timeField_)(glm::dvec3, double);
};

}  // namespace

std::unique_ptr<VolumeSource> openVectorGenerator(const std::string& spec) {
    struct Kind {
        const char* name;
        glm::dvec3 (*field)(glm::dvec3);
    };
    static const Kind kinds[] = {{"rotation", rotationField}, {"helix", helixField},
                                 {"abc", abcField},           {"taylor-green", taylorGreenField},
                                 {"shear", shearField},       {"wake", wakeField}};
    long long n = 0;
    VolumeInfo info;
    info.format = "generator";
    info.type = ScalarType::F32;
    info.components = 3;
    for (const Kind& k : kinds) {
        if (!generatorSize(spec, k.name, 64, &n)) continue;
        info.path = fmt(k.name, ":", n);
        info.dims = glm::ivec3(static_cast<int>(n));
        info.origin = glm::dvec3(-1.0);
        info.spacing = glm::dvec3(2.0 / static_cast<double>(n - 1));
        return std::make_unique<VectorGeneratorSource>(info, k.field, nullptr);
    }
    if (!generatorSize(spec, "double-gyre", 128, &n)) return nullptr;
    // [0,2] × [0,1] × [0,¼] at spacing 2/(N − 1).
    const double h = 2.0 / static_cast<double>(n - 1);
    info.path = fmt("double-gyre:", n);
    info.dims = glm::ivec3(static_cast<int>(n), static_cast<int>(std::lround(1.0 / h)) + 1,
                           static_cast<int>(std::lround(0.25 / h)) + 1);
    info.dims.z = std::max(info.dims.z, 2);
    info.origin = glm::dvec3(0.0);
    info.spacing = glm::dvec3(h);
    info.steps = 11;
    return std::make_unique<VectorGeneratorSource>(info, nullptr, doubleGyreField);
}

}  // namespace detail
}  // namespace kdswap
