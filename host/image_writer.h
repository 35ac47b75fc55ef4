// Write-behind for the host's frames: the frame loop hands over a copy of the composited frame
// and goes on with the next one while a thread of its own encodes and writes the file (PNG or
// EXR, via a temporary renamed into place). One write is in flight at a time; handing over the
// next frame waits for it. A failed write is reported by the next hand-over or by finish(), so
// the loop stops at the next frame boundary with one error line.
#pragma once

#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

#include "compositor/frame.h"
#include "src/image.h"

namespace kdswap::host {

class ImageWriter {
  public:
    ImageWriter();
    ~ImageWriter();  // finishes the write in flight
    ImageWriter(const ImageWriter&) = delete;
    ImageWriter& operator=(const ImageWriter&) = delete;

    // Copies `frame` (rgba32f, with depth when it has one) and writes it to `path` in the
    // background. Returns the error of the previous write ("" when it succeeded); this frame is
    // then not written.
    std::string submit(const std::string& path, const comp::Frame& frame,
                       const WriteOptions& options);
    // Waits for the write in flight; returns its error ("" when it succeeded or none was).
    std::string finish();

  private:
    void run();

    std::mutex mutex_;
    std::condition_variable changed_;
    bool pending_ = false;  // a job is waiting or being written
    bool stop_ = false;
    std::string path_, error_;
    WriteOptions options_;
    Image image_;  // reused across frames of one size
    std::thread thread_;
};

}  // namespace kdswap::host
