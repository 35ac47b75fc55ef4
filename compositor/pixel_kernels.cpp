// Pixel kernels: plain loops the compiler vectorises, cloned for AVX2 and baseline x86-64
// (GCC target_clones picks one at load time), and AVX2 / F16C intrinsics behind
// __builtin_cpu_supports with the plain loops as the generic path (and for the tails). Every
// kernel reads a vector (or pixel) of both inputs before it writes that of `out`, so out ==
// front or out == back, element for element, is safe; `#pragma GCC ivdep` tells the
// vectoriser so.
#include "compositor/pixel_kernels.h"

#include <algorithm>
#include <cstring>

#if defined(__x86_64__)
#include <cpuid.h>
#include <immintrin.h>
#define KDSWAP_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define KDSWAP_CLONES
#endif

namespace kdswap::comp {
namespace {

KDSWAP_CLONES void overF32(const float* f, const float* b, float* out, int n) {
#pragma GCC ivdep
    for (int i = 0; i < n; ++i) {
        const float t = 1.0f - f[4 * i + 3];
        out[4 * i + 0] = f[4 * i + 0] + t * b[4 * i + 0];
        out[4 * i + 1] = f[4 * i + 1] + t * b[4 * i + 1];
        out[4 * i + 2] = f[4 * i + 2] + t * b[4 * i + 2];
        out[4 * i + 3] = f[4 * i + 3] + t * b[4 * i + 3];
    }
}

KDSWAP_CLONES void overU8(const std::uint8_t* f, const std::uint8_t* b, std::uint8_t* out, int n) {
#pragma GCC ivdep
    for (int i = 0; i < n; ++i) {
        const std::uint32_t t = 255u - f[4 * i + 3];
        for (int c = 0; c < 4; ++c) {
            const std::uint32_t x = b[4 * i + c] * t + 128u;
            const std::uint32_t r = f[4 * i + c] + ((x + (x >> 8)) >> 8);
            out[4 * i + c] = static_cast<std::uint8_t>(r < 255u ? r : 255u);
        }
    }
}

KDSWAP_CLONES void minF32(const float* f, const float* b, float* out, int n) {
#pragma GCC ivdep
    for (int i = 0; i < n; ++i) out[i] = f[i] < b[i] ? f[i] : b[i];
}

// Coverage-aware max (kMax) or min of pixels of T (float, or uint8 codes): front empty
// (α = 0) → back, else back empty → front, else channelwise. `f > b ? f : b` and
// `f < b ? f : b` are what _mm256_max_ps / _mm256_min_ps compute, so the vector paths agree
// bit for bit.
template <bool kMax, class T>
void extremeGeneric(const T* f, const T* b, T* out, int n) {
    for (int i = 0; i < n; ++i) {
        T fp[4], bp[4];
        for (int c = 0; c < 4; ++c) fp[c] = f[4 * i + c], bp[c] = b[4 * i + c];
        const bool frontEmpty = fp[3] == T(0), backEmpty = bp[3] == T(0);
        for (int c = 0; c < 4; ++c) {
            const T m = kMax ? (fp[c] > bp[c] ? fp[c] : bp[c]) : (fp[c] < bp[c] ? fp[c] : bp[c]);
            out[4 * i + c] = frontEmpty ? bp[c] : backEmpty ? fp[c] : m;
        }
    }
}

void sumF32(const float* f, const float* b, float* out, int n) {
#pragma GCC ivdep
    for (int i = 0; i < 4 * n; ++i) out[i] = f[i] + b[i];
}

void sumU8(const std::uint8_t* f, const std::uint8_t* b, std::uint8_t* out, int n) {
#pragma GCC ivdep
    for (int i = 0; i < 4 * n; ++i) {
        const unsigned s = unsigned(f[i]) + b[i];
        out[i] = static_cast<std::uint8_t>(s < 255u ? s : 255u);
    }
}

// Half → float for all 65536 codes, built once (the generic rgba16f path).
struct HalfTable {
    float value[65536];
    HalfTable() {
        for (int h = 0; h < 65536; ++h) {
            const std::uint32_t sign = (h & 0x8000u) << 16;
            const int exponent = (h >> 10) & 0x1f;
            const std::uint32_t mantissa = h & 0x3ffu;
            std::uint32_t bits;
            if (exponent == 0) {
                // Zero or subnormal: m·2^−24, exact in float.
                float v = static_cast<float>(mantissa) * (1.0f / 16777216.0f);
                std::memcpy(&bits, &v, 4);
                bits |= sign;
            } else if (exponent == 31) {
                bits = sign | 0x7f800000u | (mantissa << 13);
            } else {
                bits = sign | static_cast<std::uint32_t>(exponent + 112) << 23 | (mantissa << 13);
            }
            std::memcpy(&value[h], &bits, 4);
        }
    }
};

const HalfTable& halfTable() {
    static const HalfTable table;
    return table;
}

void overF16Generic(const std::uint16_t* f, const std::uint16_t* b, std::uint16_t* out, int n) {
    const float* h = halfTable().value;
    for (int i = 0; i < n; ++i) {
        const float t = 1.0f - h[f[4 * i + 3]];
        float r[4];
        for (int c = 0; c < 4; ++c) r[c] = h[f[4 * i + c]] + t * h[b[4 * i + c]];
        for (int c = 0; c < 4; ++c) out[4 * i + c] = floatToHalf(r[c]);
    }
}

// rgba16f max/min: compared as floats, the input halves kept (a selection, exact).
template <bool kMax>
void extremeF16Generic(const std::uint16_t* f, const std::uint16_t* b, std::uint16_t* out, int n) {
    const float* h = halfTable().value;
    for (int i = 0; i < n; ++i) {
        std::uint16_t fp[4], bp[4];
        for (int c = 0; c < 4; ++c) fp[c] = f[4 * i + c], bp[c] = b[4 * i + c];
        const bool frontEmpty = h[fp[3]] == 0.0f, backEmpty = h[bp[3]] == 0.0f;
        for (int c = 0; c < 4; ++c) {
            const float x = h[fp[c]], y = h[bp[c]];
            const std::uint16_t m = kMax ? (x > y ? fp[c] : bp[c]) : (x < y ? fp[c] : bp[c]);
            out[4 * i + c] = frontEmpty ? bp[c] : backEmpty ? fp[c] : m;
        }
    }
}

void sumF16Generic(const std::uint16_t* f, const std::uint16_t* b, std::uint16_t* out, int n) {
    const float* h = halfTable().value;
    for (int i = 0; i < 4 * n; ++i) out[i] = floatToHalf(h[f[i]] + h[b[i]]);
}

#if defined(__x86_64__)
// Eight pixels per iteration, in 16-bit lanes, the same arithmetic as overU8 bit for bit:
// x = b·(255 − αf) + 128 ≤ 65153 and x + (x >> 8) ≤ 65407 both fit 16 bits; packus saturates.
// f + round(b·(255 − a)/255) in 16-bit lanes.
__attribute__((target("avx2"))) inline __m256i overU16(__m256i c255, __m256i c128, __m256i f16,
                                                       __m256i b16, __m256i a16) {
    const __m256i t = _mm256_sub_epi16(c255, a16);
    const __m256i x = _mm256_add_epi16(_mm256_mullo_epi16(b16, t), c128);
    const __m256i r = _mm256_srli_epi16(_mm256_add_epi16(x, _mm256_srli_epi16(x, 8)), 8);
    return _mm256_add_epi16(f16, r);
}

__attribute__((target("avx2"))) void overU8Avx2(const std::uint8_t* f, const std::uint8_t* b,
                                                std::uint8_t* out, int n) {
    const __m256i zero = _mm256_setzero_si256();
    const __m256i c255 = _mm256_set1_epi16(255);
    const __m256i c128 = _mm256_set1_epi16(128);
    // Each pixel's alpha byte (3, 7, 11, 15 of each 128-bit lane) to its four channels.
    const __m256i alphaMask =
        _mm256_setr_epi8(3, 3, 3, 3, 7, 7, 7, 7, 11, 11, 11, 11, 15, 15, 15, 15, 3, 3, 3, 3, 7, 7,
                         7, 7, 11, 11, 11, 11, 15, 15, 15, 15);
    int i = 0;
    for (; i + 8 <= n; i += 8) {
        const __m256i vf = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(f + 4 * i));
        const __m256i vb = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + 4 * i));
        const __m256i va = _mm256_shuffle_epi8(vf, alphaMask);
        const __m256i lo = overU16(c255, c128, _mm256_unpacklo_epi8(vf, zero),
                                   _mm256_unpacklo_epi8(vb, zero), _mm256_unpacklo_epi8(va, zero));
        const __m256i hi = overU16(c255, c128, _mm256_unpackhi_epi8(vf, zero),
                                   _mm256_unpackhi_epi8(vb, zero), _mm256_unpackhi_epi8(va, zero));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + 4 * i), _mm256_packus_epi16(lo, hi));
    }
    if (i < n) overU8(f + 4 * i, b + 4 * i, out + 4 * i, n - i);
}

// Each pixel's alpha byte (3, 7, 11, 15 of each 128-bit lane) to its four channels.
__attribute__((target("avx2"))) inline __m256i alphaBytes(__m256i v) {
    const __m256i alphaMask =
        _mm256_setr_epi8(3, 3, 3, 3, 7, 7, 7, 7, 11, 11, 11, 11, 15, 15, 15, 15, 3, 3, 3, 3, 7, 7,
                         7, 7, 11, 11, 11, 11, 15, 15, 15, 15);
    return _mm256_shuffle_epi8(v, alphaMask);
}

// Eight pixels per iteration: the empty masks are α == 0 spread to each pixel's four bytes.
template <bool kMax>
__attribute__((target("avx2"))) void extremeU8Avx2(const std::uint8_t* f, const std::uint8_t* b,
                                                   std::uint8_t* out, int n) {
    const __m256i zero = _mm256_setzero_si256();
    int i = 0;
    for (; i + 8 <= n; i += 8) {
        const __m256i vf = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(f + 4 * i));
        const __m256i vb = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + 4 * i));
        const __m256i frontEmpty = alphaBytes(_mm256_cmpeq_epi8(vf, zero));
        const __m256i backEmpty = alphaBytes(_mm256_cmpeq_epi8(vb, zero));
        __m256i r = kMax ? _mm256_max_epu8(vf, vb) : _mm256_min_epu8(vf, vb);
        r = _mm256_blendv_epi8(r, vf, backEmpty);
        r = _mm256_blendv_epi8(r, vb, frontEmpty);
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + 4 * i), r);
    }
    if (i < n) extremeGeneric<kMax>(f + 4 * i, b + 4 * i, out + 4 * i, n - i);
}

__attribute__((target("avx2"))) void sumU8Avx2(const std::uint8_t* f, const std::uint8_t* b,
                                               std::uint8_t* out, int n) {
    int i = 0;
    for (; i + 8 <= n; i += 8) {
        const __m256i vf = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(f + 4 * i));
        const __m256i vb = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + 4 * i));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + 4 * i), _mm256_adds_epu8(vf, vb));
    }
    if (i < n) sumU8(f + 4 * i, b + 4 * i, out + 4 * i, n - i);
}

// Two pixels (one vector of floats) of coverage-aware max/min.
template <bool kMax>
__attribute__((target("avx2"))) inline __m256 extreme2(__m256 vf, __m256 vb) {
    const __m256 zero = _mm256_setzero_ps();
    const __m256 frontEmpty =
        _mm256_cmp_ps(_mm256_permute_ps(vf, _MM_SHUFFLE(3, 3, 3, 3)), zero, _CMP_EQ_OQ);
    const __m256 backEmpty =
        _mm256_cmp_ps(_mm256_permute_ps(vb, _MM_SHUFFLE(3, 3, 3, 3)), zero, _CMP_EQ_OQ);
    __m256 r = kMax ? _mm256_max_ps(vf, vb) : _mm256_min_ps(vf, vb);
    r = _mm256_blendv_ps(r, vf, backEmpty);
    return _mm256_blendv_ps(r, vb, frontEmpty);
}

// rgba16f max/min on the codes, four pixels (16 halves) per iteration, no conversion: a half
// is sign and magnitude, so k = ±(h & 0x7fff) (sign applied as two's complement) orders
// non-NaN halves as their values do, with −0 and +0 equal (k = 0), as the float compares of
// extremeF16Generic; empty is a magnitude 0 in the alpha lane, spread to the pixel's lanes.
__attribute__((target("avx2"))) inline __m256i halfKey(__m256i h, __m256i magnitude) {
    const __m256i sign = _mm256_srai_epi16(h, 15);  // all ones where negative
    return _mm256_sub_epi16(_mm256_xor_si256(magnitude, sign), sign);
}

template <bool kMax>
__attribute__((target("avx2"))) void extremeF16Avx2(const std::uint16_t* f, const std::uint16_t* b,
                                                    std::uint16_t* out, int n) {
    const __m256i zero = _mm256_setzero_si256();
    const __m256i magnitude = _mm256_set1_epi16(0x7fff);
    // Each pixel's alpha half (bytes 6-7 and 14-15 of each 128-bit lane) to its four lanes.
    const __m256i alphaMask =
        _mm256_setr_epi8(6, 7, 6, 7, 6, 7, 6, 7, 14, 15, 14, 15, 14, 15, 14, 15, 6, 7, 6, 7, 6, 7,
                         6, 7, 14, 15, 14, 15, 14, 15, 14, 15);
    int i = 0;
    for (; i + 4 <= n; i += 4) {
        const __m256i vf = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(f + 4 * i));
        const __m256i vb = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + 4 * i));
        const __m256i mf = _mm256_and_si256(vf, magnitude), mb = _mm256_and_si256(vb, magnitude);
        const __m256i kf = halfKey(vf, mf), kb = halfKey(vb, mb);
        const __m256i frontWins = kMax ? _mm256_cmpgt_epi16(kf, kb) : _mm256_cmpgt_epi16(kb, kf);
        __m256i r = _mm256_blendv_epi8(vb, vf, frontWins);
        const __m256i frontEmpty = _mm256_shuffle_epi8(_mm256_cmpeq_epi16(mf, zero), alphaMask);
        const __m256i backEmpty = _mm256_shuffle_epi8(_mm256_cmpeq_epi16(mb, zero), alphaMask);
        r = _mm256_blendv_epi8(r, vf, backEmpty);
        r = _mm256_blendv_epi8(r, vb, frontEmpty);
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + 4 * i), r);
    }
    if (i < n) extremeF16Generic<kMax>(f + 4 * i, b + 4 * i, out + 4 * i, n - i);
}

// Over, two pixels per vector, the arithmetic of overF32 (1 − αf, product, sum; no FMA) so
// that both paths agree bit for bit; the compiler's own vectorisation of overF32 shuffles the
// channels apart and back and runs at a fraction of this.
__attribute__((target("avx2"))) void overF32Avx2(const float* f, const float* b, float* out,
                                                 int n) {
    const __m256 one = _mm256_set1_ps(1.0f);
    int i = 0;
    for (; i + 2 <= n; i += 2) {
        const __m256 vf = _mm256_loadu_ps(f + 4 * i), vb = _mm256_loadu_ps(b + 4 * i);
        const __m256 t = _mm256_sub_ps(one, _mm256_permute_ps(vf, _MM_SHUFFLE(3, 3, 3, 3)));
        _mm256_storeu_ps(out + 4 * i, _mm256_add_ps(vf, _mm256_mul_ps(t, vb)));
    }
    if (i < n) overF32(f + 4 * i, b + 4 * i, out + 4 * i, n - i);
}

// Four pixels per iteration (two vectors), then one vector, then the generic tail.
template <bool kMax>
__attribute__((target("avx2"))) void extremeF32Avx2(const float* f, const float* b, float* out,
                                                    int n) {
    int i = 0;
    for (; i + 4 <= n; i += 4) {
        const __m256 f0 = _mm256_loadu_ps(f + 4 * i), f1 = _mm256_loadu_ps(f + 4 * i + 8);
        const __m256 b0 = _mm256_loadu_ps(b + 4 * i), b1 = _mm256_loadu_ps(b + 4 * i + 8);
        _mm256_storeu_ps(out + 4 * i, extreme2<kMax>(f0, b0));
        _mm256_storeu_ps(out + 4 * i + 8, extreme2<kMax>(f1, b1));
    }
    for (; i + 2 <= n; i += 2)
        _mm256_storeu_ps(out + 4 * i,
                         extreme2<kMax>(_mm256_loadu_ps(f + 4 * i), _mm256_loadu_ps(b + 4 * i)));
    if (i < n) extremeGeneric<kMax>(f + 4 * i, b + 4 * i, out + 4 * i, n - i);
}

__attribute__((target("avx2"))) void sumF32Avx2(const float* f, const float* b, float* out, int n) {
    int i = 0;
    for (; i + 2 <= n; i += 2)
        _mm256_storeu_ps(out + 4 * i,
                         _mm256_add_ps(_mm256_loadu_ps(f + 4 * i), _mm256_loadu_ps(b + 4 * i)));
    if (i < n) sumF32(f + 4 * i, b + 4 * i, out + 4 * i, n - i);
}

bool hasAvx2() {
    static const bool has = __builtin_cpu_supports("avx2");
    return has;
}

// Two pixels per iteration: 8 halves → 8 floats, over, back to halves (nearest even).
__attribute__((target("avx2,f16c,fma"))) void overF16C(const std::uint16_t* f,
                                                       const std::uint16_t* b, std::uint16_t* out,
                                                       int n) {
    int i = 0;
    const __m256 one = _mm256_set1_ps(1.0f);
    for (; i + 2 <= n; i += 2) {
        const __m256 vf =
            _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(f + 4 * i)));
        const __m256 vb =
            _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(b + 4 * i)));
        // Broadcast each pixel's alpha to its four lanes.
        const __m256 alpha = _mm256_permute_ps(vf, _MM_SHUFFLE(3, 3, 3, 3));
        const __m256 r = _mm256_add_ps(vf, _mm256_mul_ps(_mm256_sub_ps(one, alpha), vb));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 4 * i),
                         _mm256_cvtps_ph(r, _MM_FROUND_TO_NEAREST_INT));
    }
    if (i < n) overF16Generic(f + 4 * i, b + 4 * i, out + 4 * i, n - i);
}

bool hasF16C() {
    // F16C is CPUID leaf 1, ECX bit 29 (clang's __builtin_cpu_supports does not know "f16c").
    static const bool has = [] {
        unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
        const bool f16c = __get_cpuid(1, &eax, &ebx, &ecx, &edx) && (ecx & (1u << 29)) != 0;
        return __builtin_cpu_supports("avx2") && f16c;
    }();
    return has;
}

// rgba16f sum, two pixels per iteration: 8 halves → 8 floats (exact), the float sum, back to
// halves (nearest even).
__attribute__((target("avx2,f16c"))) inline __m256 loadHalves(const std::uint16_t* p) {
    return _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
}

__attribute__((target("avx2,f16c"))) inline void storeHalves(std::uint16_t* p, __m256 v) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(p), _mm256_cvtps_ph(v, _MM_FROUND_TO_NEAREST_INT));
}

__attribute__((target("avx2,f16c"))) void floatsToHalvesF16C(const float* in, std::uint16_t* out,
                                                             std::size_t n) {
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8) storeHalves(out + i, _mm256_loadu_ps(in + i));
    for (; i < n; ++i) out[i] = floatToHalf(in[i]);
}

__attribute__((target("avx2,f16c"))) void halvesToFloatsF16C(const std::uint16_t* in, float* out,
                                                             std::size_t n) {
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8) _mm256_storeu_ps(out + i, loadHalves(in + i));
    for (; i < n; ++i) out[i] = halfToFloat(in[i]);
}

__attribute__((target("avx2,f16c"))) void sumF16C(const std::uint16_t* f, const std::uint16_t* b,
                                                  std::uint16_t* out, int n) {
    int i = 0;
    for (; i + 2 <= n; i += 2)
        storeHalves(out + 4 * i, _mm256_add_ps(loadHalves(f + 4 * i), loadHalves(b + 4 * i)));
    if (i < n) sumF16Generic(f + 4 * i, b + 4 * i, out + 4 * i, n - i);
}
#endif

// Coverage-aware max/min of any format, dispatched.
template <bool kMax>
void extremeRow(PixelFormat format, const std::uint8_t* front, const std::uint8_t* back,
                std::uint8_t* out, int n) {
    switch (format) {
        case PixelFormat::Rgba32f: {
            const auto* f = reinterpret_cast<const float*>(front);
            const auto* b = reinterpret_cast<const float*>(back);
            auto* o = reinterpret_cast<float*>(out);
#if defined(__x86_64__)
            if (hasAvx2()) return extremeF32Avx2<kMax>(f, b, o, n);
#endif
            return extremeGeneric<kMax>(f, b, o, n);
        }
        case PixelFormat::Rgba8:
#if defined(__x86_64__)
            if (hasAvx2()) return extremeU8Avx2<kMax>(front, back, out, n);
#endif
            return extremeGeneric<kMax>(front, back, out, n);
        case PixelFormat::Rgba16f: {
            const auto* f = reinterpret_cast<const std::uint16_t*>(front);
            const auto* b = reinterpret_cast<const std::uint16_t*>(back);
            auto* o = reinterpret_cast<std::uint16_t*>(out);
#if defined(__x86_64__)
            if (hasAvx2()) return extremeF16Avx2<kMax>(f, b, o, n);
#endif
            return extremeF16Generic<kMax>(f, b, o, n);
        }
    }
}

void sumRow(PixelFormat format, const std::uint8_t* front, const std::uint8_t* back,
            std::uint8_t* out, int n) {
    switch (format) {
        case PixelFormat::Rgba32f: {
            const auto* f = reinterpret_cast<const float*>(front);
            const auto* b = reinterpret_cast<const float*>(back);
            auto* o = reinterpret_cast<float*>(out);
#if defined(__x86_64__)
            if (hasAvx2()) return sumF32Avx2(f, b, o, n);
#endif
            return sumF32(f, b, o, n);
        }
        case PixelFormat::Rgba8:
#if defined(__x86_64__)
            if (hasAvx2()) return sumU8Avx2(front, back, out, n);
#endif
            return sumU8(front, back, out, n);
        case PixelFormat::Rgba16f: {
            const auto* f = reinterpret_cast<const std::uint16_t*>(front);
            const auto* b = reinterpret_cast<const std::uint16_t*>(back);
            auto* o = reinterpret_cast<std::uint16_t*>(out);
#if defined(__x86_64__)
            if (hasF16C()) return sumF16C(f, b, o, n);
#endif
            return sumF16Generic(f, b, o, n);
        }
    }
}

}  // namespace

float halfToFloat(std::uint16_t h) { return halfTable().value[h]; }

std::uint16_t floatToHalf(float value) {
    std::uint32_t x;
    std::memcpy(&x, &value, 4);
    const std::uint32_t sign = (x >> 16) & 0x8000u;
    x &= 0x7fffffffu;
    if (x >= 0x7f800000u)
        return static_cast<std::uint16_t>(sign | 0x7c00u | (x > 0x7f800000u ? 0x200u : 0));
    if (x >= 0x477ff000u) return static_cast<std::uint16_t>(sign | 0x7c00u);  // overflow → inf
    if (x < 0x38800000u) {
        // Subnormal half (or zero): round m·2^(e−150) to a multiple of 2^−24, nearest even.
        if (x < 0x33000000u) return static_cast<std::uint16_t>(sign);
        const std::uint32_t m = (x & 0x7fffffu) | 0x800000u;
        const int shift = 126 - static_cast<int>(x >> 23);  // 14..24
        std::uint32_t r = m >> shift;
        const std::uint32_t rem = m & ((1u << shift) - 1), half = 1u << (shift - 1);
        if (rem > half || (rem == half && (r & 1))) ++r;
        return static_cast<std::uint16_t>(sign | r);
    }
    // Normal: drop 13 mantissa bits, nearest even (a carry into the exponent is correct).
    std::uint32_t r = x - 0x38000000u;
    r += 0xfffu + ((r >> 13) & 1u);
    return static_cast<std::uint16_t>(sign | (r >> 13));
}

void floatsToHalves(const float* in, std::uint16_t* out, std::size_t n) {
#if defined(__x86_64__)
    if (hasF16C()) return floatsToHalvesF16C(in, out, n);
#endif
    for (std::size_t i = 0; i < n; ++i) out[i] = floatToHalf(in[i]);
}

void halvesToFloats(const std::uint16_t* in, float* out, std::size_t n) {
#if defined(__x86_64__)
    if (hasF16C()) return halvesToFloatsF16C(in, out, n);
#endif
    for (std::size_t i = 0; i < n; ++i) out[i] = halfToFloat(in[i]);
}

void overRow(PixelFormat format, const std::uint8_t* front, const std::uint8_t* back,
             std::uint8_t* out, int n) {
    if (n <= 0) return;
    switch (format) {
        case PixelFormat::Rgba32f: {
            const auto* f = reinterpret_cast<const float*>(front);
            const auto* b = reinterpret_cast<const float*>(back);
            auto* o = reinterpret_cast<float*>(out);
#if defined(__x86_64__)
            if (hasAvx2()) {
                overF32Avx2(f, b, o, n);
                return;
            }
#endif
            overF32(f, b, o, n);
            return;
        }
        case PixelFormat::Rgba8:
#if defined(__x86_64__)
            if (hasAvx2()) {
                overU8Avx2(front, back, out, n);
                return;
            }
#endif
            overU8(front, back, out, n);
            return;
        case PixelFormat::Rgba16f: {
            const auto* f = reinterpret_cast<const std::uint16_t*>(front);
            const auto* b = reinterpret_cast<const std::uint16_t*>(back);
            auto* o = reinterpret_cast<std::uint16_t*>(out);
#if defined(__x86_64__)
            if (hasF16C()) {
                overF16C(f, b, o, n);
                return;
            }
#endif
            overF16Generic(f, b, o, n);
            return;
        }
    }
}

void blendRow(BlendOp op, PixelFormat format, const std::uint8_t* front, const std::uint8_t* back,
              std::uint8_t* out, int n) {
    if (n <= 0) return;
    switch (op) {
        case BlendOp::Over:
            return overRow(format, front, back, out, n);
        case BlendOp::Max:
            return extremeRow<true>(format, front, back, out, n);
        case BlendOp::Min:
            return extremeRow<false>(format, front, back, out, n);
        case BlendOp::Sum:
            return sumRow(format, front, back, out, n);
    }
}

void minDepthRow(const float* f, const float* b, float* out, int n) { minF32(f, b, out, n); }

const char* blendKernelName() {
#if defined(__x86_64__)
    return hasF16C() ? "avx2+f16c" : hasAvx2() ? "avx2" : "generic";
#else
    return "generic";
#endif
}

}  // namespace kdswap::comp
