// The compositing engine's parts (compositor/strategies.h): the messages of a round and the
// engine that runs the schedule. One round: what leaves and the headers both ways, then the
// pixels in place or by message (round_exchange.cpp), blended into the kept strip
// (round_blend.cpp); the schedule of rounds and the frame (strategies.cpp). Internal to the
// compositor.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "compositor/communicator.h"
#include "compositor/frame.h"
#include "compositor/strategies.h"

namespace kdswap::comp::detail {

// Tags: four per round from 8000; the gather uses 8900 and 8901.
constexpr int kTagBase = 8000;
inline int tagOf(int round, int kind) { return kTagBase + 4 * round + kind; }
enum TagKind { kHeaderTag = 0, kColourTag = 1, kDepthTag = 2, kEncodedTag = 3 };

// kLz4 and kHalf are flags on top of kRaw/kRle (kHalf: rgba32f colours travel as halves).
enum Encoding : int { kRaw = 0, kRle = 1, kLz4 = 2, kHalf = 4 };

struct Header {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    int width = 0, height = 0, format = 0, withDepth = 0;
    int op = 0;  // BlendOp: every rank must blend alike
    std::uint32_t orderHash = 0;
    int encoding = kRaw;
    long long payload = 0;   // bytes on the wire (encoded messages)
    long long rawBytes = 0;  // lz4: bytes after decompression
    Rect rect() const { return {x0, y0, x1, y1}; }
};

struct Round {
    std::vector<int> members;  // comm ranks in visibility order
    std::vector<Rect> parts;   // kept part of each member
    int mine = 0;              // this rank's index in members
};

// One input of a round read in place: a frame of the image's layout and the rectangle of it
// that counts (elsewhere transparent).
struct Source {
    const std::uint8_t* colour = nullptr;
    const float* depth = nullptr;
    Rect rect;
};

// The per-thread engine: buffers reused across frames.
class Engine {
  public:
    CompositeResult run(const Communicator& comm, Frame& image, const std::vector<int>& order,
                        const std::vector<std::pair<int, int>>& foldPairs,
                        const CompositeOptions& options, CompositeStats& st);

  private:
    // Returns whether the result went into options_.deliverTo's frame (`deliver` asks for it).
    // A round: what each member gets (describeSends), the headers both ways (exchangeHeaders,
    // which returns the kept strip's new active rectangle), then either the strip composed from
    // the members' frames in place (composeInPlace) or the pixels by message, blended as they
    // arrive (exchangeAndBlend).
    bool runRound(const Round& round, int roundIndex, bool deliver);
    void describeSends(const Round& round, bool encoded);
    Rect exchangeHeaders(const Round& round, int roundIndex, const Rect& keptActive);
    void composeInPlace(const Round& round, const Rect& keptActive, const Rect& grown,
                        bool deliver);
    void exchangeAndBlend(const Round& round, int roundIndex, bool encoded, const Rect& keptActive,
                          const Rect& grown);
    // The receives of a round's pixels, by band (returns how many); and its sends.
    int postReceives(const Round& round, int roundIndex, bool encoded, Requests& recvs);
    void postSends(const Round& round, int roundIndex, Requests& sends);
    void composeRows(const std::vector<Source>& chain, const Rect& grown, std::uint8_t* outColour,
                     float* outDepth);
    std::size_t encode(const Rect& rect, std::vector<std::uint8_t>& out);
    void blendPacked(const std::uint8_t* colour, const float* depth, const Rect& rect, bool inFront,
                     bool half = false);
    void blendRle(const std::uint8_t* data, std::size_t bytes, const Rect& rect, bool inFront,
                  bool half);
    void blendMessage(int j, bool inFront);
    void blendSpan(const std::uint8_t* colour, const float* depth, int x, int y, int n,
                   bool inFront);
    // Colours as they travel: copied, or rgba32f rounded to halves (wireHalf_). Returns the
    // bytes written.
    std::size_t putColours(std::uint8_t* out, const std::uint8_t* colour, std::size_t n) const;
    // The frame's colours for n travelled ones: `colour` itself, or its halves widened.
    const std::uint8_t* wideColours(const std::uint8_t* colour, std::size_t n, bool half);

    const Communicator* comm_ = nullptr;
    Frame* image_ = nullptr;
    std::vector<int> cuts_, covering_;  // composeRows, per row
    std::vector<int> toWindow_;         // comm rank → rank of options_.shared's window
    CompositeOptions options_;
    CompositeStats* st_ = nullptr;
    std::uint32_t orderHash_ = 0;
    std::size_t bpp_ = 0;
    Rect active_;
    std::size_t lastRawBytes_ = 0;  // what encode() produced before lz4
    bool wireHalf_ = false;         // this round's messages carry half colours

    std::vector<Header> headersOut_, headersIn_;
    std::vector<std::vector<std::uint8_t>> sendBufs_, recvBufs_;
    std::vector<std::uint8_t> packBuf_, decodeBuf_;
    std::vector<float> widened_;
    // A round's receives: the (member, band) of each in the order posted, and the receives
    // still due per [band·k + member].
    std::vector<std::pair<int, int>> recvOwner_;
    std::vector<int> pending_;
};

}  // namespace kdswap::comp::detail
