// A tagged, length-prefixed byte stream for variable-size payloads that travel with the
// per-frame parameters: each record is tag (u32), length (u64), bytes. And, for messages
// between the ranks of one job (the same layout on every side), plain values back to back:
// appendPlain / takePlain.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "src/log.h"

namespace kdswap {

class ByteWriter {
  public:
    template <typename T>
    void put(std::uint32_t tag, const T& value) {
        static_assert(std::is_trivially_copyable_v<T>);
        putBytes(tag, &value, sizeof(T));
    }
    template <typename T>
    void putVector(std::uint32_t tag, const std::vector<T>& values) {
        static_assert(std::is_trivially_copyable_v<T>);
        putBytes(tag, values.data(), values.size() * sizeof(T));
    }
    void putBytes(std::uint32_t tag, const void* data, std::uint64_t size) {
        append(&tag, sizeof tag);
        append(&size, sizeof size);
        append(data, size);
    }
    const std::vector<char>& bytes() const { return bytes_; }
    std::vector<char>& bytes() { return bytes_; }

  private:
    void append(const void* data, std::size_t size) {
        if (size == 0) return;
        const char* p = static_cast<const char*>(data);
        bytes_.insert(bytes_.end(), p, p + size);
    }
    std::vector<char> bytes_;
};

// Reads what ByteWriter wrote. Bytes that are not such a stream (a wrong tag, a record larger
// than what is left, a size that does not fit the type) throw kdswap::Error "wire: …", never
// read past the end: the stream may come from another process.
class ByteReader {
  public:
    explicit ByteReader(const std::vector<char>& bytes) : bytes_(bytes) {}

    template <typename T>
    T get(std::uint32_t tag) {
        static_assert(std::is_trivially_copyable_v<T>);
        T value;
        const std::uint64_t size = header(tag);
        if (size != sizeof(T))
            throw Error(fmt("wire: record ", tag, " holds ", size, " bytes, expected ", sizeof(T)));
        std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
        pos_ += sizeof(T);
        return value;
    }
    template <typename T>
    std::vector<T> getVector(std::uint32_t tag) {
        static_assert(std::is_trivially_copyable_v<T>);
        const std::uint64_t size = header(tag);
        if (size % sizeof(T) != 0)
            throw Error(fmt("wire: record ", tag, " holds ", size, " bytes, not a whole number of ",
                            sizeof(T), "-byte values"));
        std::vector<T> values(size / sizeof(T));
        if (size) std::memcpy(values.data(), bytes_.data() + pos_, size);
        pos_ += size;
        return values;
    }
    bool done() const { return pos_ == bytes_.size(); }
    // Whether the next record has tag `tag` (false at the end of the stream).
    bool at(std::uint32_t tag) const {
        std::uint32_t got = 0;
        if (bytes_.size() - pos_ < sizeof got) return false;
        std::memcpy(&got, bytes_.data() + pos_, sizeof got);
        return got == tag;
    }

  private:
    std::uint64_t header(std::uint32_t tag) {
        std::uint32_t got = 0;
        std::uint64_t size = 0;
        if (bytes_.size() - pos_ < sizeof got + sizeof size)
            throw Error(fmt("wire: the stream ends before record ", tag));
        std::memcpy(&got, bytes_.data() + pos_, sizeof got);
        std::memcpy(&size, bytes_.data() + pos_ + sizeof got, sizeof size);
        pos_ += sizeof got + sizeof size;
        if (got != tag) throw Error(fmt("wire: record ", got, " where ", tag, " was expected"));
        // Compared against what is left, so that no size wraps the sum around.
        if (size > bytes_.size() - pos_)
            throw Error(fmt("wire: record ", tag, " claims ", size, " bytes, ",
                            bytes_.size() - pos_, " are left"));
        return size;
    }
    const std::vector<char>& bytes_;
    std::size_t pos_ = 0;
};

// `n` trivially copyable values appended to `out` as they lie in memory.
template <typename T>
void appendPlain(std::vector<char>& out, const T* values, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    const char* p = reinterpret_cast<const char*>(values);
    out.insert(out.end(), p, p + n * sizeof(T));
}
template <typename T>
void appendPlain(std::vector<char>& out, const T& value) {
    appendPlain(out, &value, 1);
}

// The same read back from `in` at *at (advanced); a read past the end is a KDSWAP_CHECK.
template <typename T>
void takePlain(const std::vector<char>& in, std::size_t* at, T* values, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    KDSWAP_CHECK_LE(*at + n * sizeof(T), in.size());
    std::memcpy(values, in.data() + *at, n * sizeof(T));
    *at += n * sizeof(T);
}
template <typename T>
T takePlain(const std::vector<char>& in, std::size_t* at) {
    T value;
    takePlain(in, at, &value, 1);
    return value;
}

}  // namespace kdswap
