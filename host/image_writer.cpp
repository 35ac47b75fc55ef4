// The write-behind thread (see image_writer.h).
#include "host/image_writer.h"

#include <cstring>

#include "src/log.h"

namespace kdswap::host {

ImageWriter::ImageWriter() : thread_([this] { run(); }) {}

ImageWriter::~ImageWriter() {
    {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [this] { return !pending_; });
        stop_ = true;
    }
    changed_.notify_all();
    thread_.join();
}

std::string ImageWriter::submit(const std::string& path, const comp::Frame& frame,
                                const WriteOptions& options) {
    KDSWAP_CHECK(frame.format == comp::PixelFormat::Rgba32f);
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return !pending_; });
    std::string previous;
    previous.swap(error_);
    if (!previous.empty()) return previous;
    const bool withDepth = !frame.depth.empty();
    if (image_.width() != frame.width || image_.height() != frame.height ||
        image_.hasDepth() != withDepth)
        image_ = Image(frame.width, frame.height, withDepth);
    const std::size_t pixels = static_cast<std::size_t>(frame.width) * frame.height;
    std::memcpy(image_.rgba(), frame.color.data(), pixels * sizeof(glm::vec4));
    if (withDepth) std::memcpy(image_.depth(), frame.depth.data(), pixels * sizeof(float));
    path_ = path;
    options_ = options;
    pending_ = true;
    lock.unlock();
    changed_.notify_all();
    return "";
}

std::string ImageWriter::finish() {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return !pending_; });
    std::string error;
    error.swap(error_);
    return error;
}

void ImageWriter::run() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
        changed_.wait(lock, [this] { return pending_ || stop_; });
        if (!pending_) return;
        // The loop does not touch the job while it is pending: write without the lock.
        lock.unlock();
        std::string error;
        try {
            writeImage(path_, image_, options_);
        } catch (const Error& e) {
            error = e.what();
        }
        lock.lock();
        error_ = error;
        pending_ = false;
        changed_.notify_all();
    }
}

}  // namespace kdswap::host
