// Resampling a brick's voxels to its texture grid (see resample.h for the contract). Each
// axis is one sparse matrix that composes, in double precision, the antisymmetric extension
// beyond the volume's edge, the optional Gaussian low-pass and the Catmull–Rom interpolation;
// the three matrices are applied as separable passes over contiguous rows and slices.
#include "src/resample.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "src/log.h"

namespace kdswap {
namespace {

// Downsampling by `factor` (source voxels per output step) > 1 low-passes with a discrete
// Gaussian of σ = factor/2, truncated at ⌈3σ⌉ (it keeps 99.7% of the mass, and the kernel is
// renormalized, so constants and, being symmetric, linear fields pass unchanged).
int gaussianRadius(double factor) {
    return factor > 1.0 ? static_cast<int>(std::ceil(1.5 * factor)) : 0;
}

// One output sample as a weighted sum of source voxels along one axis.
struct Tap {
    int index;  // source voxel index along the axis (global)
    float weight;
};
struct AxisMatrix {
    std::vector<std::vector<Tap>> rows;  // one per output sample
    int usedLo = std::numeric_limits<int>::max();
    int usedHi = std::numeric_limits<int>::min();  // inclusive
};

// Catmull–Rom weights for taps i0−1 … i0+2 at fraction u ∈ [0,1).
void catmullRom(double u, double w[4]) {
    const double u2 = u * u, u3 = u2 * u;
    w[0] = 0.5 * (-u3 + 2.0 * u2 - u);
    w[1] = 0.5 * (3.0 * u3 - 5.0 * u2 + 2.0);
    w[2] = 0.5 * (-3.0 * u3 + 4.0 * u2 + u);
    w[3] = 0.5 * (u3 - u2);
}

// Builds the matrix of one axis: `count` samples at t_j = lo + j·(hi − lo)/(count − 1) over a
// volume of `n` voxels along the axis, of which [srcLo, srcHi) are in the data.
AxisMatrix buildAxis(double lo, double hi, int count, int n, int srcLo, int srcHi, double factor) {
    KDSWAP_CHECK_GE(count, 1);
    const int radius = gaussianRadius(factor);
    std::vector<double> gauss(static_cast<std::size_t>(2 * radius + 1), 1.0);
    if (radius > 0) {
        const double sigma = 0.5 * factor;
        double sum = 0.0;
        for (int k = -radius; k <= radius; ++k) {
            gauss[static_cast<std::size_t>(k + radius)] = std::exp(-k * k / (2.0 * sigma * sigma));
            sum += gauss[static_cast<std::size_t>(k + radius)];
        }
        for (double& g : gauss) g /= sum;
    }
    AxisMatrix m;
    m.rows.resize(static_cast<std::size_t>(count));
    std::vector<double> acc(static_cast<std::size_t>(srcHi - srcLo), 0.0);
    // Antisymmetric extension beyond the edges, v[−k] = 2·v[0] − v[k] and
    // v[n−1+k] = 2·v[n−1] − v[n−1−k], applied recursively: it continues linear data linearly
    // however far out. A one-voxel axis extends as a constant.
    auto add = [&](auto&& self, int i, double w) -> void {
        if (n == 1) i = 0;
        if (i < 0) {
            self(self, 0, 2.0 * w);
            self(self, -i, -w);
        } else if (i > n - 1) {
            self(self, n - 1, 2.0 * w);
            self(self, 2 * (n - 1) - i, -w);
        } else {
            if (i < srcLo || i >= srcHi)
                checkFailed(__FILE__, __LINE__,
                            fmt("resampling needs voxel ", i, " outside the data range [", srcLo,
                                ", ", srcHi, "): the ghost width is too small"));
            acc[static_cast<std::size_t>(i - srcLo)] += w;
        }
    };
    for (int j = 0; j < count; ++j) {
        const double t =
            (count == 1 || j == count - 1) ? (j == 0 ? lo : hi) : lo + j * (hi - lo) / (count - 1);
        const int i0 = static_cast<int>(std::floor(t));
        double c[4];
        catmullRom(t - i0, c);
        std::fill(acc.begin(), acc.end(), 0.0);
        // out_j = Σ_m c_m · g[i0+m],  g[s] = Σ_k w_k · v[s+k]  (v extended beyond the edges).
        for (int mi = 0; mi < 4; ++mi) {
            if (c[mi] == 0.0) continue;
            for (int k = -radius; k <= radius; ++k)
                add(add, i0 + mi - 1 + k, c[mi] * gauss[static_cast<std::size_t>(k + radius)]);
        }
        // Exactly-zero weights are dropped so a NaN voxel spreads only where it contributes.
        for (int i = 0; i < srcHi - srcLo; ++i) {
            const double w = acc[static_cast<std::size_t>(i)];
            if (w == 0.0) continue;
            m.rows[static_cast<std::size_t>(j)].push_back({srcLo + i, static_cast<float>(w)});
            m.usedLo = std::min(m.usedLo, srcLo + i);
            m.usedHi = std::max(m.usedHi, srcLo + i);
        }
    }
    KDSWAP_CHECK_LE(m.usedLo, m.usedHi);
    return m;
}

void finishRange(ResampledBrick& out) {
    float lo = std::numeric_limits<float>::infinity();
    float hi = -lo;
    for (float v : out.values) {
        if (!std::isfinite(v)) continue;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    if (lo > hi) lo = hi = 0.0f;
    out.minValue = lo;
    out.maxValue = hi;
}

ResampledBrick resampleNative(const VolumeRegion& data, const Brick& brick, glm::ivec3 volumeDims) {
    const Box3d tex = textureIndexDomain(brick, volumeDims);
    const glm::ivec3 lo(glm::floor(tex.lo)), hi(glm::ceil(tex.hi));
    KDSWAP_CHECK(data.box.contains(lo) && data.box.contains(hi));
    ResampledBrick out;
    out.indexDomain = {glm::dvec3(lo), glm::dvec3(hi)};
    out.ownedIndexRegion = brick.ownedIndexRegion;
    // A zero-width axis (a one-voxel volume axis) gets its sample twice, so every axis of the
    // texture has at least two samples.
    out.dims = glm::max(hi - lo + 1, glm::ivec3(2));
    out.values.resize(static_cast<std::size_t>(out.dims.x) * out.dims.y * out.dims.z);
    std::size_t o = 0;
    for (int z = 0; z < out.dims.z; ++z)
        for (int y = 0; y < out.dims.y; ++y)
            for (int x = 0; x < out.dims.x; ++x)
                out.values[o++] = data.at(glm::min(lo + glm::ivec3(x, y, z), hi));
    finishRange(out);
    return out;
}

}  // namespace

int ghostWidth(const Box3i& owned, const BrickResolution& resolution) {
    // Native: the texture domain [lo − 3, hi + 2] (owned voxel boundaries plus kTextureMargin)
    // holds three voxels beyond the owned ones on each side.
    const int margin = static_cast<int>(std::ceil(kTextureMargin + 0.5));
    if (resolution.native) return margin;
    KDSWAP_CHECK_GE(resolution.res, 2);
    // Resampled: samples lie in the texture domain; Catmull–Rom reaches 2 voxels beyond a
    // sample (1 more than needed, kept as margin) and the Gaussian ⌈3σ⌉ more. The factor uses
    // the unclamped domain width, an upper bound of what resampleBrick uses.
    int radius = 0;
    for (int a = 0; a < 3; ++a) {
        const double factor = (owned.extent()[a] + 2.0 * kTextureMargin) / (resolution.res - 1);
        radius = std::max(radius, gaussianRadius(factor));
    }
    return margin + 2 + radius;
}

Box3d textureIndexDomain(const Brick& brick, glm::ivec3 volumeDims) {
    const glm::dvec3 maxIndex(volumeDims - 1);
    return {glm::clamp(brick.ownedIndexRegion.lo - kTextureMargin, glm::dvec3(0.0), maxIndex),
            glm::clamp(brick.ownedIndexRegion.hi + kTextureMargin, glm::dvec3(0.0), maxIndex)};
}

ResampledBrick resampleBrick(const VolumeRegion& data, const Brick& brick, glm::ivec3 volumeDims,
                             const BrickResolution& resolution) {
    KDSWAP_CHECK_EQ(static_cast<long long>(data.values.size()), data.box.voxelCount());
    if (resolution.native) return resampleNative(data, brick, volumeDims);
    KDSWAP_CHECK_GE(resolution.res, 2);
    const int res = resolution.res;
    const Box3d tex = textureIndexDomain(brick, volumeDims);

    AxisMatrix axes[3];
    for (int a = 0; a < 3; ++a) {
        const double factor = (tex.hi[a] - tex.lo[a]) / (res - 1);
        axes[a] = buildAxis(tex.lo[a], tex.hi[a], res, volumeDims[a], data.box.lo[a],
                            data.box.hi[a], factor);
    }
    const glm::ivec3 e = data.box.extent();
    const int y0 = axes[1].usedLo, ny = axes[1].usedHi - y0 + 1;
    const int z0 = axes[2].usedLo, nz = axes[2].usedHi - z0 + 1;
    const std::size_t n = static_cast<std::size_t>(res);

    // Pass x: every source row the y and z passes use, to res samples.
    std::vector<float> px(n * static_cast<std::size_t>(ny) * nz);
    for (int z = 0; z < nz; ++z)
        for (int y = 0; y < ny; ++y) {
            const float* src =
                data.values.data() + (static_cast<std::size_t>(z0 + z - data.box.lo.z) * e.y +
                                      static_cast<std::size_t>(y0 + y - data.box.lo.y)) *
                                         e.x;
            float* dst = px.data() + (static_cast<std::size_t>(z) * ny + y) * n;
            for (std::size_t j = 0; j < n; ++j) {
                float s = 0.0f;
                for (const Tap& t : axes[0].rows[j]) s += t.weight * src[t.index - data.box.lo.x];
                dst[j] = s;
            }
        }
    // Pass y: output rows as weighted sums of whole x-rows (contiguous).
    std::vector<float> py(n * n * static_cast<std::size_t>(nz), 0.0f);
    for (int z = 0; z < nz; ++z)
        for (std::size_t j = 0; j < n; ++j) {
            float* dst = py.data() + (static_cast<std::size_t>(z) * n + j) * n;
            for (const Tap& t : axes[1].rows[j]) {
                const float* src =
                    px.data() + (static_cast<std::size_t>(z) * ny + (t.index - y0)) * n;
                for (std::size_t x = 0; x < n; ++x) dst[x] += t.weight * src[x];
            }
        }
    // Pass z: output slices as weighted sums of whole xy-slices.
    ResampledBrick out;
    out.dims = glm::ivec3(res);
    out.indexDomain = tex;
    out.ownedIndexRegion = brick.ownedIndexRegion;
    out.values.assign(n * n * n, 0.0f);
    const std::size_t slice = n * n;
    for (std::size_t j = 0; j < n; ++j) {
        float* dst = out.values.data() + j * slice;
        for (const Tap& t : axes[2].rows[j]) {
            const float* src = py.data() + static_cast<std::size_t>(t.index - z0) * slice;
            for (std::size_t i = 0; i < slice; ++i) dst[i] += t.weight * src[i];
        }
    }
    finishRange(out);
    return out;
}

}  // namespace kdswap
