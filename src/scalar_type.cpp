// Names and sizes of the stored scalar types, and their conversion to and from float data
// values (byte order, NIfTI scaling, rounding and clamping for integer writers).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include "src/io/volume_io_detail.h"
#include "src/log.h"

namespace kdswap {

const char* scalarTypeName(ScalarType type) {
    switch (type) {
        case ScalarType::U8:
            return "u8";
        case ScalarType::I8:
            return "i8";
        case ScalarType::U16:
            return "u16";
        case ScalarType::I16:
            return "i16";
        case ScalarType::U32:
            return "u32";
        case ScalarType::I32:
            return "i32";
        case ScalarType::F32:
            return "f32";
        case ScalarType::F64:
            return "f64";
    }
    return "?";
}

ScalarType parseScalarType(const std::string& name, const std::string& what) {
    const ScalarType all[] = {ScalarType::U8,  ScalarType::I8,  ScalarType::U16, ScalarType::I16,
                              ScalarType::U32, ScalarType::I32, ScalarType::F32, ScalarType::F64};
    for (ScalarType t : all)
        if (name == scalarTypeName(t)) return t;
    throw Error(fmt(what, ": unknown scalar type '", name,
                    "', expected one of u8 i8 u16 i16 u32 i32 f32 f64"));
}

std::size_t scalarTypeSize(ScalarType type) {
    switch (type) {
        case ScalarType::U8:
        case ScalarType::I8:
            return 1;
        case ScalarType::U16:
        case ScalarType::I16:
            return 2;
        case ScalarType::U32:
        case ScalarType::I32:
        case ScalarType::F32:
            return 4;
        case ScalarType::F64:
            return 8;
    }
    return 0;
}

namespace detail {

bool hostIsBigEndian() {
    const std::uint16_t one = 1;
    unsigned char first;
    std::memcpy(&first, &one, 1);
    return first == 0;
}

void swapBytes(unsigned char* bytes, std::size_t count, std::size_t elementSize) {
    if (elementSize < 2) return;
    for (std::size_t i = 0; i < count; ++i) {
        unsigned char* e = bytes + i * elementSize;
        for (std::size_t a = 0, b = elementSize - 1; a < b; ++a, --b) std::swap(e[a], e[b]);
    }
}

namespace {

template <typename T>
void decodeAs(const unsigned char* bytes, std::size_t count, bool swap, double slope, double inter,
              float* out) {
    const bool scaled = slope != 0.0 && std::isfinite(slope);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t i = 0; i < count; ++i) {
        unsigned char b[sizeof(T)];
        std::memcpy(b, bytes + i * sizeof(T), sizeof(T));
        if (swap) swapBytes(b, 1, sizeof(T));
        T raw;
        std::memcpy(&raw, b, sizeof(T));
        float v;
        if (scaled) {
            v = static_cast<float>(slope * static_cast<double>(raw) + inter);
        } else {
            v = static_cast<float>(raw);
        }
        out[i] = std::isfinite(v) ? v : nan;
    }
}

template <typename T>
void encodeAs(const std::vector<float>& values, double slope, double inter, unsigned char* out) {
    for (std::size_t i = 0; i < values.size(); ++i) {
        double v = values[i];
        if (slope != 0.0) v = (v - inter) / slope;
        T stored;
        if constexpr (std::is_integral_v<T>) {
            const double lo = static_cast<double>(std::numeric_limits<T>::lowest());
            const double hi = static_cast<double>(std::numeric_limits<T>::max());
            stored = std::isnan(v) ? T(0) : static_cast<T>(std::clamp(std::nearbyint(v), lo, hi));
        } else {
            stored = static_cast<T>(v);
        }
        std::memcpy(out + i * sizeof(T), &stored, sizeof(T));
    }
}

}  // namespace

void decodeValues(const unsigned char* bytes, std::size_t count, ScalarType type, bool bigEndian,
                  double slope, double inter, float* out) {
    const bool swap = bigEndian != hostIsBigEndian();
    switch (type) {
        case ScalarType::U8:
            return decodeAs<std::uint8_t>(bytes, count, swap, slope, inter, out);
        case ScalarType::I8:
            return decodeAs<std::int8_t>(bytes, count, swap, slope, inter, out);
        case ScalarType::U16:
            return decodeAs<std::uint16_t>(bytes, count, swap, slope, inter, out);
        case ScalarType::I16:
            return decodeAs<std::int16_t>(bytes, count, swap, slope, inter, out);
        case ScalarType::U32:
            return decodeAs<std::uint32_t>(bytes, count, swap, slope, inter, out);
        case ScalarType::I32:
            return decodeAs<std::int32_t>(bytes, count, swap, slope, inter, out);
        case ScalarType::F32:
            return decodeAs<float>(bytes, count, swap, slope, inter, out);
        case ScalarType::F64:
            return decodeAs<double>(bytes, count, swap, slope, inter, out);
    }
}

std::vector<unsigned char> encodeValues(const std::vector<float>& values, ScalarType type,
                                        bool bigEndian, double slope, double inter) {
    const std::size_t size = scalarTypeSize(type);
    std::vector<unsigned char> out(values.size() * size);
    switch (type) {
        case ScalarType::U8:
            encodeAs<std::uint8_t>(values, slope, inter, out.data());
            break;
        case ScalarType::I8:
            encodeAs<std::int8_t>(values, slope, inter, out.data());
            break;
        case ScalarType::U16:
            encodeAs<std::uint16_t>(values, slope, inter, out.data());
            break;
        case ScalarType::I16:
            encodeAs<std::int16_t>(values, slope, inter, out.data());
            break;
        case ScalarType::U32:
            encodeAs<std::uint32_t>(values, slope, inter, out.data());
            break;
        case ScalarType::I32:
            encodeAs<std::int32_t>(values, slope, inter, out.data());
            break;
        case ScalarType::F32:
            encodeAs<float>(values, slope, inter, out.data());
            break;
        case ScalarType::F64:
            encodeAs<double>(values, slope, inter, out.data());
            break;
    }
    if (bigEndian != hostIsBigEndian()) swapBytes(out.data(), values.size(), size);
    return out;
}

}  // namespace detail
}  // namespace kdswap
