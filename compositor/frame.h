// The compositing engine's frame (compositor/strategies.h): one rank's premultiplied RGBA in a
// chosen pixel format, optionally with depth, meaningful inside `active`. The renderer
// composites rgba32f frames (the layout of an Image's glm::vec4 pixels); the benchmark
// (`kdswap bench composite`) also rgba8 and rgba16f.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "src/image.h"

namespace kdswap::comp {

enum class PixelFormat { Rgba8, Rgba16f, Rgba32f };

inline std::size_t bytesPerPixel(PixelFormat f) {
    return f == PixelFormat::Rgba8 ? 4 : f == PixelFormat::Rgba16f ? 8 : 16;
}

// A pixel array that owns its memory (like a std::vector) or lives in memory lent to it (a
// rank's slot of a node's shared window: compositor/shared_frames.h). Copies always own: a
// copy of a lent array is a private snapshot. Resizing a lent array to another size makes it
// own again; assign() to the same size writes into the lent memory.
template <class T>
class Pixels {
  public:
    Pixels() = default;
    Pixels(const Pixels& other) : own_(other.begin(), other.end()) { point(); }
    Pixels(Pixels&& other) noexcept { *this = std::move(other); }
    Pixels& operator=(const Pixels& other) {
        if (this != &other) {
            if (lent_ && size_ == other.size_)
                std::copy(other.begin(), other.end(), data_);
            else
                own_.assign(other.begin(), other.end()), lent_ = false, point();
        }
        return *this;
    }
    Pixels& operator=(Pixels&& other) noexcept {
        own_ = std::move(other.own_);
        lent_ = other.lent_, data_ = other.data_, size_ = other.size_;
        if (!lent_) point();
        other.own_.clear(), other.lent_ = false, other.point();
        return *this;
    }

    // Moves the contents into `memory` (at least size() elements, outliving this array's use).
    void lend(T* memory) {
        std::copy(begin(), end(), memory);
        own_ = {}, lent_ = true, data_ = memory;
    }
    // Copies lent contents back into memory of its own (before the lender frees it).
    void reclaim() {
        if (!lent_) return;
        own_.assign(begin(), end()), lent_ = false, point();
    }
    bool lent() const { return lent_; }

    T* data() { return data_; }
    const T* data() const { return data_; }
    std::size_t size() const { return size_; }
    bool empty() const { return size_ == 0; }
    T* begin() { return data_; }
    T* end() { return data_ + size_; }
    const T* begin() const { return data_; }
    const T* end() const { return data_ + size_; }
    T& operator[](std::size_t i) { return data_[i]; }
    const T& operator[](std::size_t i) const { return data_[i]; }

    void assign(std::size_t n, const T& value) {
        if (lent_ && n == size_) {
            std::fill(begin(), end(), value);
            return;
        }
        own_.assign(n, value), lent_ = false, point();
    }
    void resize(std::size_t n) {
        if (lent_ && n == size_) return;
        if (lent_) own_.assign(begin(), begin() + std::min(n, size_));
        own_.resize(n), lent_ = false, point();
    }

    friend bool operator==(const Pixels& a, const Pixels& b) {
        return a.size_ == b.size_ && std::equal(a.begin(), a.end(), b.begin());
    }

  private:
    void point() { data_ = own_.data(), size_ = own_.size(); }

    std::vector<T> own_;
    bool lent_ = false;
    T* data_ = nullptr;
    std::size_t size_ = 0;
};

struct Frame {
    PixelFormat format = PixelFormat::Rgba32f;
    int width = 0;
    int height = 0;
    Rect active;                 // pixels outside are transparent and never read
    Pixels<std::uint8_t> color;  // width·height·bytesPerPixel, row 0 at the top
    Pixels<float> depth;         // empty, or width·height (kNoDepth where empty)
};

}  // namespace kdswap::comp
