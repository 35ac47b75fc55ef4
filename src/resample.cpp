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

// The low-pass's weights for taps −radius … radius (renormalized), {1} without one.
std::vector<double> gaussianKernel(double factor) {
    const int radius = gaussianRadius(factor);
    std::vector<double> g(static_cast<std::size_t>(2 * radius + 1), 1.0);
    if (radius == 0) return g;
    const double sigma = 0.5 * factor;
    double sum = 0.0;
    for (int k = -radius; k <= radius; ++k)
        sum += g[k + radius] = std::exp(-k * k / (2.0 * sigma * sigma));
    for (double& w : g) w /= sum;
    return g;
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

// Antisymmetric extension beyond the edges of an axis of n voxels, v[−k] = 2·v[0] − v[k] and
// v[n−1+k] = 2·v[n−1] − v[n−1−k], applied recursively: it continues linear data linearly
// however far out. A one-voxel axis extends as a constant. Tap (i, w) becomes taps inside
// [0, n − 1], each handed to sink(index, weight).
template <typename Sink>
void extendAntisymmetric(int i, double w, int n, Sink&& sink) {
    if (n == 1) i = 0;
    if (i < 0) {
        extendAntisymmetric(0, 2.0 * w, n, sink);
        extendAntisymmetric(-i, -w, n, sink);
    } else if (i > n - 1) {
        extendAntisymmetric(n - 1, 2.0 * w, n, sink);
        extendAntisymmetric(2 * (n - 1) - i, -w, n, sink);
    } else {
        sink(i, w);
    }
}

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
    const std::vector<double> gauss = gaussianKernel(factor);
    AxisMatrix m;
    m.rows.resize(static_cast<std::size_t>(count));
    std::vector<double> acc(static_cast<std::size_t>(srcHi - srcLo), 0.0);
    auto add = [&](int voxel, double weight) {
        extendAntisymmetric(voxel, weight, n, [&](int i, double w) {
            if (i < srcLo || i >= srcHi)
                checkFailed(__FILE__, __LINE__,
                            fmt("resampling needs voxel ", i, " outside the data range [", srcLo,
                                ", ", srcHi, "): the ghost width is too small"));
            acc[static_cast<std::size_t>(i - srcLo)] += w;
        });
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
            for (int k = -radius; k <= radius; ++k) add(i0 + mi - 1 + k, c[mi] * gauss[k + radius]);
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

    // Passes x and y, one source slice at a time (so that only one slice of the x pass is
    // held): x, every source row the y pass uses to res samples; y, output rows as weighted
    // sums of whole x-rows (contiguous).
    std::vector<float> px(n * static_cast<std::size_t>(ny));
    std::vector<float> py(n * n * static_cast<std::size_t>(nz), 0.0f);
    for (int z = 0; z < nz; ++z) {
        for (int y = 0; y < ny; ++y) {
            const float* src =
                data.values.data() + (static_cast<std::size_t>(z0 + z - data.box.lo.z) * e.y +
                                      static_cast<std::size_t>(y0 + y - data.box.lo.y)) *
                                         e.x;
            float* dst = px.data() + static_cast<std::size_t>(y) * n;
            for (std::size_t j = 0; j < n; ++j) {
                float s = 0.0f;
                for (const Tap& t : axes[0].rows[j]) s += t.weight * src[t.index - data.box.lo.x];
                dst[j] = s;
            }
        }
        for (std::size_t j = 0; j < n; ++j) {
            float* dst = py.data() + (static_cast<std::size_t>(z) * n + j) * n;
            for (const Tap& t : axes[1].rows[j]) {
                const float* src = px.data() + static_cast<std::size_t>(t.index - y0) * n;
                for (std::size_t x = 0; x < n; ++x) dst[x] += t.weight * src[x];
            }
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

namespace kdswap {
namespace {

double texelCoordinate(const TextureLayout& layout, int axis, int j) {
    const double lo = layout.indexDomain.lo[axis], hi = layout.indexDomain.hi[axis];
    const int n = layout.dims[axis];
    return j == n - 1 ? hi : lo + j * (hi - lo) / (n - 1);
}

// The low-pass factor along each of the volume's index axes: the world extent of one texel
// (texels are axis-aligned boxes) along the axis, in voxels.
glm::dvec3 lowPassFactors(const VolumeInfo& volume, const TextureLayout& layout,
                          const VolumeInfo& grid) {
    glm::dvec3 texel;
    for (int a = 0; a < 3; ++a)
        texel[a] = grid.spacing[a] * (layout.indexDomain.hi[a] - layout.indexDomain.lo[a]) /
                   std::max(layout.dims[a] - 1, 1);
    glm::dvec3 factor;
    for (int j = 0; j < 3; ++j)
        factor[j] = glm::length(volume.direction[j] * texel) / volume.spacing[j];
    return factor;
}

// Index box of the volume that the texels' points map into (continuous), unclamped.
Box3d mappedBox(const VolumeInfo& volume, const TextureLayout& layout, const VolumeInfo& grid) {
    Box3d box{glm::dvec3(std::numeric_limits<double>::infinity()),
              glm::dvec3(-std::numeric_limits<double>::infinity())};
    for (int c = 0; c < 8; ++c) {
        const glm::dvec3 p =
            volume.indexFromWorld(grid.worldFromIndex(layout.indexDomain.corner(c)));
        box.lo = glm::min(box.lo, p);
        box.hi = glm::max(box.hi, p);
    }
    return box;
}

// A point this close outside the volume's box (in voxels) still counts as inside: the
// rounding of the two transforms, not a position beyond the data.
constexpr double kEdgeTolerance = 1e-6;

// Taps of one axis at continuous index p (in [0, n − 1]), after the antisymmetric extension:
// Catmull–Rom's four, each folded back into the volume.
int axisTaps(double p, int n, int taps[8], double weights[8]) {
    int count = 0;
    auto add = [&](int voxel, double weight) {
        extendAntisymmetric(voxel, weight, n, [&](int i, double w) {
            for (int k = 0; k < count; ++k)
                if (taps[k] == i) {
                    weights[k] += w;
                    return;
                }
            taps[count] = i;
            weights[count++] = w;
        });
    };
    const int i0 = static_cast<int>(std::floor(p));
    double c[4];
    catmullRom(p - i0, c);
    for (int m = 0; m < 4; ++m)
        if (c[m] != 0.0) add(i0 + m - 1, c[m]);
    return count;
}

// The separable Gaussian low-pass of resampleBrick, along each axis with a factor > 1, over
// `region` (taps beyond the volume extended antisymmetrically, beyond the region clamped to
// it: those voxels lie outside what resampleOnto reads).
VolumeRegion lowPass(const VolumeRegion& region, glm::ivec3 volumeDims, glm::dvec3 factor) {
    VolumeRegion out = region;
    const glm::ivec3 e = region.box.extent();
    for (int a = 0; a < 3; ++a) {
        const int radius = gaussianRadius(factor[a]);
        if (radius == 0) continue;
        const std::vector<double> g = gaussianKernel(factor[a]);
        const VolumeRegion in = out;
        const int n = volumeDims[a];
        const int lo = region.box.lo[a], hi = region.box.hi[a] - 1;
        auto voxel = [&](glm::ivec3 q, int i) {
            q[a] = std::clamp(i, lo, hi);
            return static_cast<double>(in.at(q));
        };
        for (int z = 0; z < e.z; ++z)
            for (int y = 0; y < e.y; ++y)
                for (int x = 0; x < e.x; ++x) {
                    glm::ivec3 q = region.box.lo + glm::ivec3(x, y, z);
                    double s = 0.0;
                    for (int k = -radius; k <= radius; ++k)
                        extendAntisymmetric(q[a] + k, g[k + radius], n,
                                            [&](int i, double w) { s += w * voxel(q, i); });
                    out.values[(static_cast<std::size_t>(z) * e.y + y) * e.x + x] =
                        static_cast<float>(s);
                }
    }
    return out;
}

}  // namespace

TextureLayout textureLayout(const Brick& brick, glm::ivec3 gridDims,
                            const BrickResolution& resolution) {
    const Box3d tex = textureIndexDomain(brick, gridDims);
    TextureLayout layout;
    layout.ownedIndexRegion = brick.ownedIndexRegion;
    if (resolution.native) {
        const glm::dvec3 lo = glm::floor(tex.lo), hi = glm::ceil(tex.hi);
        layout.indexDomain = {lo, hi};
        layout.dims = glm::max(glm::ivec3(hi - lo) + 1, glm::ivec3(2));
    } else {
        layout.indexDomain = tex;
        layout.dims = glm::ivec3(resolution.res);
    }
    return layout;
}

Box3i sourceRegion(const VolumeInfo& volume, const TextureLayout& layout, const VolumeInfo& grid,
                   bool label) {
    const Box3d p = mappedBox(volume, layout, grid);
    const glm::dvec3 factor = lowPassFactors(volume, layout, grid);
    Box3i box;
    for (int a = 0; a < 3; ++a) {
        // Catmull–Rom reads floor(p) − 1 … floor(p) + 2, the low-pass its radius beyond.
        const int reach = label ? 1 : 2 + gaussianRadius(factor[a]);
        const double lo = std::max(p.lo[a], -1.0), hi = std::min(p.hi[a], double(volume.dims[a]));
        box.lo[a] = std::max(static_cast<int>(std::floor(lo)) - reach, 0);
        box.hi[a] = std::min(static_cast<int>(std::floor(hi)) + reach + 1, volume.dims[a]);
        if (p.hi[a] < -kEdgeTolerance || p.lo[a] > volume.dims[a] - 1 + kEdgeTolerance) return {};
    }
    return box;
}

ResampledBrick resampleOnto(const VolumeRegion& data, const VolumeInfo& volume,
                            const TextureLayout& layout, const VolumeInfo& grid, bool label) {
    ResampledBrick out;
    out.dims = layout.dims;
    out.indexDomain = layout.indexDomain;
    out.ownedIndexRegion = layout.ownedIndexRegion;
    const std::size_t n = static_cast<std::size_t>(layout.dims.x) * layout.dims.y * layout.dims.z;
    out.values.assign(n, std::numeric_limits<float>::quiet_NaN());
    if (data.box.empty()) {
        finishRange(out);
        return out;
    }
    const VolumeRegion source =
        label ? data : lowPass(data, volume.dims, lowPassFactors(volume, layout, grid));
    const glm::dvec3 maxIndex(volume.dims - 1);
    // index = volumeFromGrid · (grid index, 1): one affine map per texel.
    const glm::dmat4 volumeFromGrid =
        glm::inverse(volume.worldFromIndexMatrix()) * grid.worldFromIndexMatrix();
    std::size_t o = 0;
    for (int z = 0; z < layout.dims.z; ++z)
        for (int y = 0; y < layout.dims.y; ++y)
            for (int x = 0; x < layout.dims.x; ++x, ++o) {
                const glm::dvec3 q(texelCoordinate(layout, 0, x), texelCoordinate(layout, 1, y),
                                   texelCoordinate(layout, 2, z));
                glm::dvec3 p(volumeFromGrid * glm::dvec4(q, 1.0));
                if (glm::any(glm::lessThan(p, glm::dvec3(-kEdgeTolerance))) ||
                    glm::any(glm::greaterThan(p, maxIndex + kEdgeTolerance)))
                    continue;
                p = glm::clamp(p, glm::dvec3(0.0), maxIndex);
                if (label) {
                    out.values[o] = source.at(glm::ivec3(glm::floor(p + 0.5)));
                    continue;
                }
                int taps[3][8];
                double weights[3][8];
                int counts[3];
                for (int a = 0; a < 3; ++a)
                    counts[a] = axisTaps(p[a], volume.dims[a], taps[a], weights[a]);
                double s = 0.0;
                for (int k = 0; k < counts[2]; ++k)
                    for (int j = 0; j < counts[1]; ++j) {
                        const double wkj = weights[2][k] * weights[1][j];
                        for (int i = 0; i < counts[0]; ++i)
                            s += wkj * weights[0][i] *
                                 source.at({taps[0][i], taps[1][j], taps[2][k]});
                    }
                out.values[o] = static_cast<float>(s);
            }
    finishRange(out);
    return out;
}

}  // namespace kdswap
