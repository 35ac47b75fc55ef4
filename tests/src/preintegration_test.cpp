// The pre-integration table against an independent direct integral of each segment: a dense
// front-to-back integration (kDense midpoint sub-steps through TransferFunction::lookup, in
// double), at bin values and at random (front, back) pairs, with bounds derived below for the
// renderer test's transfer function (opacity ramp with a kink, colour with a sin(9s) term);
// segments whose value range maps to zero opacity are exactly zero; and the opacity of a
// constant segment composes with the length, α(2L) = 1 − (1 − α(L))².
//
// Notation: a segment runs from s_f to s_b, Δs = |s_b − s_f|, ℓ = L/u (length per opacity unit
// distance), τ(s) = −ln(1 − α(s)) the extinction per unit distance (so that a sub-segment's
// α_m = 1 − (1 − α)^(ℓ/n) = 1 − exp(−τ·ℓ/n)), h = (max − min)/255 a table bin.
#include "src/preintegration.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <vector>

namespace kdswap {
namespace {

constexpr int kBins = PreintegrationTable::kSize;
constexpr double kBin = 1.0 / (kBins - 1);  // h, on a [0, 1] transfer function
constexpr int kDense = 2048;
// The table holds floats, the bilinear lookup runs in float: a few units of 2⁻²⁴ on values ≤ 1.
constexpr double kFloat = 4.0 / (1 << 24);

// The renderer test's transfer function (tests/node/volume_renderer_test.cpp, rampTf(0.25,
// 0.6)): α(s) = αmax·(s − s0)₊/(1 − s0); colour (s, 1 − s, ½ + ½·sin 9s). Also the bounds on
// its derivatives that the error bounds below use.
struct RampTf {
    double s0 = 0.25;
    double alphaMax = 0.6;

    TransferFunction tf() const {
        std::vector<glm::vec4> table(TransferFunction::kTableSize);
        for (int i = 0; i < TransferFunction::kTableSize; ++i) {
            const double x = static_cast<double>(i) / (TransferFunction::kTableSize - 1);
            const double a = std::max(0.0, (x - s0) / (1.0 - s0)) * alphaMax;
            table[i] =
                glm::vec4(static_cast<float>(x), static_cast<float>(1.0 - x),
                          static_cast<float>(0.5 + 0.5 * std::sin(9.0 * x)), static_cast<float>(a));
        }
        return TransferFunction(0.0, 1.0, table);
    }
    // α' above s0; also the jump of τ' at the kink (τ' = α'/(1 − α), α = 0 there).
    double slope() const { return alphaMax / (1.0 - s0); }
    double tauMax() const { return -std::log(1.0 - alphaMax); }
    double tauPrimeMax() const { return slope() / (1.0 - alphaMax); }
    double tauSecondMax() const { return tauPrimeMax() * tauPrimeMax(); }  // α'²/(1 − α)²
    // Channel k ∈ {r, g, b, α} as the integrand's colour c_k (α: c ≡ 1): its largest value,
    // |c'| and |c''| over [0, 1].
    double cMax(int) const { return 1.0; }
    double cPrime(int k) const { return k < 2 ? 1.0 : k == 2 ? 4.5 : 0.0; }
    double cSecond(int k) const { return k == 2 ? 40.5 : 0.0; }
    double cAt(int k, double s) const {
        const double c[4] = {s, 1.0 - s, 0.5 + 0.5 * std::sin(9.0 * s), 1.0};
        return c[k];
    }
};

// The direct integral: n midpoint sub-segments front to back, each classified as
// α_m = 1 − (1 − α(s_m))^(ℓ/n), premultiplied (C, A) in double.
glm::dvec4 directSegment(const TransferFunction& tf, double sf, double sb, double ell, int n) {
    glm::dvec3 c(0.0);
    double a = 0.0;
    for (int m = 0; m < n; ++m) {
        const glm::vec4 e = tf.lookup(sf + (m + 0.5) / n * (sb - sf));
        if (!(e.a > 0.0f)) continue;
        const double am = 1.0 - std::pow(1.0 - double(e.a), ell / n);
        c += (1.0 - a) * am * glm::dvec3(e);
        a += (1.0 - a) * am;
    }
    return {c, a};
}

// The header's recipe: n midpoint sub-segments, each α_m the sub-segment opacity of the
// transfer function's entries interpolated linearly at s_m (the colour likewise), in double.
glm::dvec4 documentedSegment(const TransferFunction& tf, double sf, double sb, double ell, int n) {
    const std::vector<glm::vec4>& e = tf.table();
    const double last = static_cast<double>(e.size() - 1);
    glm::dvec3 c(0.0);
    double a = 0.0;
    for (int m = 0; m < n; ++m) {
        const double s = sf + (m + 0.5) / n * (sb - sf);
        const double x =
            std::clamp((s - tf.rangeMin()) / (tf.rangeMax() - tf.rangeMin()) * last, 0.0, last);
        const std::size_t k0 = std::min(static_cast<std::size_t>(x), e.size() - 2);
        const double f = x - static_cast<double>(k0);
        const auto corrected = [&](std::size_t k) {
            return 1.0 - std::pow(1.0 - double(e[k].a), ell / n);
        };
        const double am = (1.0 - f) * corrected(k0) + f * corrected(k0 + 1);
        if (!(am > 0.0)) continue;
        const glm::dvec3 rgb = (1.0 - f) * glm::dvec3(e[k0]) + f * glm::dvec3(e[k0 + 1]);
        c += (1.0 - a) * am * rgb;
        a += (1.0 - a) * am;
    }
    return {c, a};
}

// What the recipe's interpolated correction adds to the direct integral's error: per
// sub-segment the correction's curvature over one transfer-function entry, e(1 − e)·Δα²/
// (8(1 − α)²) with e = ℓ/n and Δα the ramp's rise over an entry; A = 1 − Π(1 − α_m) takes n of
// them, and the colour C = Σ c_m·α_m·Π_{l<m}(1 − α_l) twice that times c_max.
double correctionBound(const RampTf& r, double ell, int n, int k) {
    const double e = ell / n;
    const double rise = r.slope() / (TransferFunction::kTableSize - 1);
    const double opacity =
        n * std::abs(e * (1.0 - e)) * rise * rise / (8.0 * (1.0 - r.alphaMax) * (1.0 - r.alphaMax));
    return k == 3 ? opacity : 2.0 * r.cMax(k) * opacity;
}

glm::dvec4 entry(const PreintegrationTable& t, int i, int j) {
    return glm::dvec4(t.table()[static_cast<std::size_t>(j) * kBins + i]);
}

// The sub-segment count the header documents: from 4 up to 48 as |j − i| grows.
int documentedSubsegments(int i, int j) { return std::clamp(2 * std::abs(j - i) + 4, 4, 48); }

// The midpoint rule's error at a bin entry (Δs, n sub-segments), per channel k.
//  Opacity: A = 1 − exp(−ℓ·∫₀¹τ(s(x))dx) exactly, the table uses the midpoint sum of the same
//  integral, and 1 − e^(−I) is 1-Lipschitz: |ΔA| ≤ ℓ·|midpoint error of ∫τ|. Over x ∈ [0, 1]
//  the integrand's second derivative is τ''·Δs² (error ≤ τ''Δs²/(24n²)) and the kink at s0 a
//  jump of κ·Δs in its slope (error ≤ κΔs·(1/n)²/8 in the one sub-segment that holds it):
//    E_A = ℓ·(κΔs/8 + τ''Δs²/24)/n².
//  Colour: C = ∫c dA. Summation by parts bounds the part from the weights' errors by
//  (max c + total variation of c)·E_A (the prefix sums of the opacity err by ≤ E_A too); the
//  part from c varying inside each sub-segment is ∫(c − c(x_m))·a dx, a = dA/dx ≤ ℓτmax with
//  |a'| ≤ ℓ(τ'Δs + ℓτmax²): per sub-segment ≤ (|c_x|·|a'| + ½|c_xx|·a)·δ³/12, δ = 1/n:
//    E_C = (c_max + |c'|Δs)·E_A + (|c'|Δs·|a'| + ½|c''|Δs²·ℓτmax)/(12n²).
//  (The transfer function's table makes c piecewise linear; its slope jumps add no more than a
//  smooth c'' of the same total does over a sub-segment.)
double midpointBound(const RampTf& r, double ell, double ds, int n, int k) {
    const double n2 = double(n) * n;
    const double ea = ell * (r.slope() * ds / 8.0 + r.tauSecondMax() * ds * ds / 24.0) / n2;
    if (k == 3) return ea;
    const double aMax = ell * r.tauMax();
    const double aPrime = ell * (r.tauPrimeMax() * ds + ell * r.tauMax() * r.tauMax());
    return (r.cMax(k) + r.cPrime(k) * ds) * ea +
           (r.cPrime(k) * ds * aPrime + 0.5 * r.cSecond(k) * ds * ds * aMax) / (12.0 * n2);
}

// The bilinear interpolation's error between bins, per channel k, beyond the corners' own.
//  Kink: near s0 the table is c_k(s0)·κ_A·h·ψ(u, v) with κ_A = ℓ·κ the slope of a constant
//  segment's opacity there and ψ the mean of (s − θ)₊ over the segment from u to v in bin
//  units; the bilinear interpolant of ψ over the cells around the kink is off by at most 3/16
//  (on the diagonal, kink in the middle of the bin: a constant segment; checked over every
//  kink position and the 7×7 cells around it by brute force when this bound was written).
//  Smooth: h²/8·(|T_ff| + |T_bb|) (the tensor-product bound; bilinear is exact in the mixed
//  term), with T = ∫₀¹c(s)·a dt, ∂s/∂f = 1 − t ≤ 1, a = ℓτ·E, E = exp(−ℓ∫₀ᵗτ):
//    |a| ≤ ℓτmax,  |a_f| ≤ ℓτ'(1 + ℓτmax),  |a_ff| ≤ ℓτ'' + 2ℓ²τ'² + ℓτmax·(ℓ²τ'² + ℓτ''),
//    |T_ff| ≤ |c''|·|a| + 2|c'|·|a_f| + c_max·|a_ff|.
double bilinearBound(const RampTf& r, double ell, int k) {
    const double kink = 3.0 / 16.0 * r.cAt(k, r.s0) * ell * r.slope() * kBin;
    const double t1 = r.tauPrimeMax(), t2 = r.tauSecondMax(), t0 = r.tauMax();
    const double a = ell * t0, af = ell * t1 * (1.0 + ell * t0);
    const double aff =
        ell * t2 + 2.0 * ell * ell * t1 * t1 + ell * t0 * (ell * ell * t1 * t1 + ell * t2);
    const double second = r.cSecond(k) * a + 2.0 * r.cPrime(k) * af + r.cMax(k) * aff;
    return kink + kBin * kBin / 8.0 * 2.0 * second;
}

// The renderer test's two tables (a step of 1.2 and its half, at an opacity unit of 1.5), and a
// thick segment (ℓ = 3) where the sub-segment counts matter most.
struct Case {
    double length, unit;
};
const Case kCases[] = {{1.2, 1.5}, {0.6, 1.5}, {3.0, 1.0}};

TEST(Preintegration, EntriesFollowTheDocumentedQuadrature) {
    // The header's recipe, implemented here independently: agreement to the float rounding of
    // the stored entry (every structural slip — the index order, a shifted bin, the exponent,
    // straight instead of premultiplied colour — is far larger).
    const RampTf r;
    const TransferFunction tf = r.tf();
    for (const Case& c : kCases) {
        const PreintegrationTable t(tf, c.length, c.unit);
        ASSERT_EQ(t.table().size(), static_cast<std::size_t>(kBins) * kBins);
        EXPECT_EQ(t.rangeMin(), 0.0);
        EXPECT_EQ(t.rangeMax(), 1.0);
        double worst = 0.0;
        for (int j = 0; j < kBins; j += 3)
            for (int i = 0; i < kBins; i += 1) {
                const glm::dvec4 want = documentedSegment(tf, i * kBin, j * kBin, c.length / c.unit,
                                                          documentedSubsegments(i, j));
                const glm::dvec4 got = entry(t, i, j);
                for (int k = 0; k < 4; ++k) worst = std::max(worst, std::abs(got[k] - want[k]));
            }
        EXPECT_LE(worst, kFloat) << "L = " << c.length << ", u = " << c.unit;
    }
}

TEST(Preintegration, BinEntriesMatchTheDirectIntegral) {
    const RampTf r;
    const TransferFunction tf = r.tf();
    for (const Case& c : kCases) {
        const double ell = c.length / c.unit;
        const PreintegrationTable t(tf, c.length, c.unit);
        double worst[4] = {0, 0, 0, 0};
        for (int j = 0; j < kBins; j += 5)
            for (int i = 0; i < kBins; i += 5) {
                const glm::dvec4 exact = directSegment(tf, i * kBin, j * kBin, ell, kDense);
                const glm::dvec4 got = entry(t, i, j);
                const int n = documentedSubsegments(i, j);
                for (int k = 0; k < 4; ++k) {
                    const double err = std::abs(got[k] - exact[k]);
                    worst[k] = std::max(worst[k], err);
                    // The dense integral's own error is the same bound at kDense: (48/2048)²
                    // of it, covered by kFloat.
                    ASSERT_LE(err, midpointBound(r, ell, std::abs(j - i) * kBin, n, k) +
                                       correctionBound(r, ell, n, k) + kFloat)
                        << "entry (" << i << ", " << j << ") channel " << k << ", L = " << c.length;
                }
            }
        // Measured (L = 1.2, u = 1.5): ≤ 5e-5 in every channel, against a bound of ~9e-5 for
        // the opacity; the colour bound is loose (~1e-3) but the previous test pins the entries.
        RecordProperty("worst_bin_alpha_L" + std::to_string(int(c.length * 10)),
                       std::to_string(worst[3]));
    }
}

// The table's lookup at random (front, back) pairs, and densely around the opacity kink, within
// the corners' own error plus the bilinear bound. Returns the largest error per channel.
glm::dvec4 lookupErrors(const RampTf& r, const TransferFunction& tf, const PreintegrationTable& t,
                        double ell, const std::vector<glm::dvec2>& pairs) {
    glm::dvec4 worst(0.0);
    std::map<std::pair<int, int>, glm::dvec4> cornerError;  // |entry − direct| per bin pair
    for (const glm::dvec2 p : pairs) {
        const glm::dvec4 exact = directSegment(tf, p.x, p.y, ell, kDense);
        const glm::vec4 got = t.lookup(p.x, p.y);
        // The four entries the lookup blends and their own errors against the direct integral.
        const int i = std::min(static_cast<int>(p.x / kBin), kBins - 2);
        const int j = std::min(static_cast<int>(p.y / kBin), kBins - 2);
        glm::dvec4 corner(0.0);
        for (int dj = 0; dj < 2; ++dj)
            for (int di = 0; di < 2; ++di) {
                const auto key = std::make_pair(i + di, j + dj);
                auto it = cornerError.find(key);
                if (it == cornerError.end()) {
                    const glm::dvec4 e =
                        directSegment(tf, key.first * kBin, key.second * kBin, ell, kDense);
                    it = cornerError.emplace(key, glm::abs(entry(t, key.first, key.second) - e))
                             .first;
                }
                corner = glm::max(corner, it->second);
            }
        for (int k = 0; k < 4; ++k) {
            const double err = std::abs(double(got[k]) - exact[k]);
            worst[k] = std::max(worst[k], err);
            EXPECT_LE(err, corner[k] + bilinearBound(r, ell, k) + kFloat)
                << "lookup(" << p.x << ", " << p.y << ") channel " << k;
        }
    }
    return worst;
}

std::vector<glm::dvec2> samplePairs(unsigned seed, int count, double s0) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<glm::dvec2> pairs;
    for (int k = 0; k < count; ++k) {
        double f = unit(rng), b = unit(rng);
        if (k % 3 == 0) b = std::clamp(f + 0.02 * (unit(rng) - 0.5), 0.0, 1.0);  // short ones
        pairs.emplace_back(f, b);
    }
    // Densely over the bins around the kink, where the error peaks.
    const int k0 = static_cast<int>(s0 / kBin);
    for (int ci = k0 - 1; ci <= k0 + 1; ++ci)
        for (int cj = k0 - 1; cj <= k0 + 1; ++cj)
            for (int p = 0; p < 10; ++p)
                for (int q = 0; q < 10; ++q)
                    pairs.emplace_back((ci + p / 10.0) * kBin, (cj + q / 10.0) * kBin);
    return pairs;
}

TEST(Preintegration, LookupBetweenBinsIsWithinTheBilinearBound) {
    const RampTf r;
    const TransferFunction tf = r.tf();
    const std::vector<glm::dvec2> pairs = samplePairs(7, 800, r.s0);
    for (const Case& c : kCases) {
        const PreintegrationTable t(tf, c.length, c.unit);
        lookupErrors(r, tf, t, c.length / c.unit, pairs);
    }
}

TEST(Preintegration, BoundIsTightEnoughToSeeAHalfBinSlip) {
    // The classic texture-coordinate slip: a lookup half a bin off. The bound must catch it,
    // or the test above could not fail.
    const RampTf r;
    const TransferFunction tf = r.tf();
    const double ell = 1.2 / 1.5;
    const PreintegrationTable t(tf, 1.2, 1.5);
    double worst = 0.0;
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> unit(0.0, 1.0 - kBin);
    for (int k = 0; k < 300; ++k) {
        const double f = unit(rng), b = unit(rng);
        const double slipped = t.lookup(f + 0.5 * kBin, b + 0.5 * kBin).a;
        worst = std::max(worst, std::abs(slipped - directSegment(tf, f, b, ell, kDense).a));
    }
    const double allowed = 1e-4 + bilinearBound(r, ell, 3);  // corners ≤ 1e-4 (measured 4e-5)
    EXPECT_GT(worst, allowed);
}

// tests/node/volume_renderer_test.cpp assumes a lookup within 3e-4 of the exact segment for
// this transfer function at a step of 1.2 (and 0.6) and a unit of 1.5. Measured: 2.8e-4
// (opacity, at s_f = s_b ≈ 0.2502, on the diagonal next to the kink) and 1.4e-4 at 0.6. The
// derived worst case is higher — 3/16·κ_A·h = 4.7e-4 for a kink in the middle of a bin, plus
// the corners and the smooth term (bilinearBound: 5.2e-4 in all): 3e-4 holds because the kink
// sits 3/4 into bin 63 and the transfer function's 1024-entry table softens it over a quarter
// of a bin. Only segments at the kink come near it; elsewhere the error is ≤ 5e-5.
TEST(Preintegration, TheRendererTestsAssumptionHolds) {
    const RampTf r;
    const TransferFunction tf = r.tf();
    const std::vector<glm::dvec2> pairs = samplePairs(11, 400, r.s0);
    for (double length : {1.2, 0.6}) {
        const PreintegrationTable t(tf, length, 1.5);
        const glm::dvec4 worst = lookupErrors(r, tf, t, length / 1.5, pairs);
        for (int k = 0; k < 4; ++k) EXPECT_LE(worst[k], 3e-4) << "L = " << length << " ch " << k;
        RecordProperty("worst_lookup_alpha_L" + std::to_string(int(length * 10)),
                       std::to_string(worst[3]));
    }
}

TEST(Preintegration, ZeroOpacityRangesGiveExactlyZero) {
    // Opacity only on [0.40, 0.55] and above 0.9: any value range whose opacity the transfer
    // function's maxOpacity says is zero, widened by one bin (the empty-space skip's
    // convention), must give exactly zero for every segment inside it, between bins too.
    std::vector<glm::vec4> table(TransferFunction::kTableSize);
    for (int i = 0; i < TransferFunction::kTableSize; ++i) {
        const double x = static_cast<double>(i) / (TransferFunction::kTableSize - 1);
        const double a = (x >= 0.40 && x <= 0.55) ? 0.5 : x >= 0.9 ? (x - 0.9) * 5.0 : 0.0;
        table[i] = glm::vec4(0.3f, 0.6f, 0.9f, static_cast<float>(a));
    }
    const TransferFunction tf(0.0, 1.0, table);
    const PreintegrationTable t(tf, 2.0, 0.7);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    int emptyRanges = 0, checked = 0;
    for (int k = 0; k < 4000; ++k) {
        double lo = unit(rng), hi = unit(rng);
        if (lo > hi) std::swap(lo, hi);
        if (k % 2) hi = std::min(1.0, lo + 0.1 * unit(rng));
        if (tf.maxOpacity(lo - kBin, hi + kBin) > 0.0f) continue;
        ++emptyRanges;
        std::uniform_real_distribution<double> inside(lo, hi);
        for (int m = 0; m < 20; ++m) {
            const double f = m == 0 ? lo : inside(rng), b = m == 1 ? hi : inside(rng);
            const glm::vec4 v = t.lookup(f, b);
            ++checked;
            ASSERT_EQ(v, glm::vec4(0.0f))
                << "lookup(" << f << ", " << b << ") in [" << lo << ", " << hi << "]";
        }
    }
    EXPECT_GT(emptyRanges, 500);  // the ranges below 0.40 and between 0.55 and 0.9
    // And the other way: a range with opacity is not zero (the test could fail).
    EXPECT_GT(t.lookup(0.45, 0.45).a, 0.0f);
    EXPECT_GT(t.lookup(0.3, 0.6).a, 0.0f);  // crosses the band
    EXPECT_GT(checked, 0);
}

TEST(Preintegration, ConstantSegmentOpacityComposesWithLength) {
    // s_f = s_b: the segment is uniform, so twice the length is the segment twice over:
    // α(2L) = 1 − (1 − α(L))², and the colour stays c·α: C(2L) = C(L)·(2 − α(L)). Bound: the
    // float rounding of the two stored entries (≤ 2⁻²⁴ each, the derivative 2(1 − α) ≤ 2), and
    // each entry's interpolated correction off the exact one (correctionBound, 4 sub-segments;
    // through the same derivative for the shorter table).
    const RampTf r;
    const TransferFunction tf = r.tf();
    for (const Case& c : kCases) {
        const PreintegrationTable once(tf, c.length, c.unit), twice(tf, 2.0 * c.length, c.unit);
        for (int i = 0; i < kBins; ++i) {
            const glm::dvec4 a = entry(once, i, i), b = entry(twice, i, i);
            const double want = 1.0 - (1.0 - a.a) * (1.0 - a.a);
            const double ell = c.length / c.unit;
            const auto off = [&](int k) {
                return correctionBound(r, 2.0 * ell, 4, k) + 2.0 * correctionBound(r, ell, 4, k);
            };
            EXPECT_NEAR(b.a, want, 3.0 / (1 << 24) + off(3)) << "bin " << i << ", L = " << c.length;
            for (int k = 0; k < 3; ++k)
                EXPECT_NEAR(b[k], a[k] * (2.0 - a.a), 3.0 / (1 << 24) + 2.0 * off(k))
                    << "bin " << i << " ch " << k;
            // And against the closed form of a uniform segment: 1 − (1 − α(s))^(L/u).
            const double alpha = tf.lookup(i * kBin).a;
            EXPECT_NEAR(a.a, 1.0 - std::pow(1.0 - alpha, ell),
                        kFloat + correctionBound(r, ell, 4, 3))
                << i;
        }
    }
}

}  // namespace
}  // namespace kdswap
