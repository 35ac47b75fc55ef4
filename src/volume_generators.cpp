// Volumes computed on the fly, with no file: the Marschner–Lobb test signal and a radial
// "sphere" field, both over [−1,1]³ on an N³ grid (origin −1, spacing 2/(N−1)), so tests and
// benchmarks have data with known analytic values at any size.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>

#include "src/flow/vector_fields.h"
#include "src/io/volume_io_detail.h"
#include "src/log.h"
#include "src/parse.h"

namespace kdswap {

double marschnerLobb(glm::dvec3 p) {
    // ρ(x,y,z) = (1 − sin(πz/2) + α(1 + ρr(√(x²+y²)))) / (2(1 + α)),
    // ρr(r) = cos(2π f_M cos(πr/2)), f_M = 6, α = 0.25 (Marschner & Lobb 1994).
    constexpr double fM = 6.0, alpha = 0.25, pi = 3.14159265358979323846;
    const double r = std::sqrt(p.x * p.x + p.y * p.y);
    const double rhoR = std::cos(2.0 * pi * fM * std::cos(pi * r / 2.0));
    return (1.0 - std::sin(pi * p.z / 2.0) + alpha * (1.0 + rhoR)) / (2.0 * (1.0 + alpha));
}

double sphereField(glm::dvec3 p) { return std::clamp(1.0 - glm::length(p), 0.0, 1.0); }

namespace detail {
namespace {

class GeneratorSource final : public VolumeSource {
  public:
    GeneratorSource(VolumeInfo info, double (*field)(glm::dvec3))
        : info_(std::move(info)), field_(field) {}
    const VolumeInfo& info() const override { return info_; }
    VolumeRegion read(const Box3i& box) override {
        checkRegion(info_, box);
        VolumeRegion region;
        region.box = box;
        region.values.reserve(static_cast<std::size_t>(box.voxelCount()));
        for (int z = box.lo.z; z < box.hi.z; ++z)
            for (int y = box.lo.y; y < box.hi.y; ++y)
                for (int x = box.lo.x; x < box.hi.x; ++x)
                    region.values.push_back(
                        static_cast<float>(field_(info_.worldFromIndex(glm::dvec3(x, y, z)))));
        return region;
    }

  private:
    VolumeInfo info_;
    double (*field_)(glm::dvec3);
};

}  // namespace

bool generatorSize(const std::string& spec, const std::string& name, long long defaultN,
                   long long* n) {
    if (spec.compare(0, name.size(), name) != 0) return false;
    const std::string rest = spec.substr(name.size());
    if (!rest.empty() && rest[0] != ':') return false;
    *n = defaultN;
    if (!rest.empty()) {
        const std::string digits = rest.substr(1);
        if (digits.empty() || !std::isdigit(static_cast<unsigned char>(digits[0])) ||
            !parseLong(digits, n))
            throw Error(
                fmt("volume '", spec, "': expected ", name, "[:N] with N an integer grid size"));
    }
    if (*n < 2) throw Error(fmt("volume '", spec, "': grid size ", *n, ": expected at least 2"));
    checkDims(spec, "grid size", *n, *n, *n);
    return true;
}

std::unique_ptr<VolumeSource> openGenerator(const std::string& spec) {
    struct Kind {
        const char* name;
        int defaultN;
        double (*field)(glm::dvec3);
    };
    static const Kind kinds[] = {{"marschner-lobb", 41, marschnerLobb},
                                 {"sphere", 128, sphereField}};
    for (const Kind& k : kinds) {
        long long n = 0;
        if (!generatorSize(spec, k.name, k.defaultN, &n)) continue;
        VolumeInfo info;
        info.path = fmt(k.name, ":", n);
        info.format = "generator";
        info.dims = glm::ivec3(static_cast<int>(n));
        info.type = ScalarType::F32;
        info.origin = glm::dvec3(-1.0);
        info.spacing = glm::dvec3(2.0 / static_cast<double>(n - 1));
        return std::make_unique<GeneratorSource>(info, k.field);
    }
    return openVectorGenerator(spec);
}

}  // namespace detail
}  // namespace kdswap
