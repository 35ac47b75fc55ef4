// IceT's ordered blend on benchmark images, for the kdswap/IceT comparison. Everything IceT
// needs is set here per call, on a fresh context: one tile = the whole frame on rank 0, the
// sequential strategy (one tile) with binary swap or radix-k inside it, ordered blending in
// the caller's visibility order, and each rank's active rectangle as the valid-pixels viewport
// of a pre-rendered image (icetCompositeImage), so IceT sees what a renderer would hand it.
#include "compositor/icet/icet_compositor.h"

#include <IceT.h>
#include <IceTMPI.h>

#include <algorithm>
#include <cstring>
#include <numeric>

#include "src/log.h"
#include "src/statistics.h"

namespace kdswap::comp {
namespace {

// Aborts on any error IceT recorded since the last call (icetGetError clears it).
void checkIcet(const char* what) {
    IceTEnum error = icetGetError();
    if (error != ICET_NO_ERROR)
        checkFailed(__FILE__, __LINE__,
                    fmt("IceT error 0x", std::hex, static_cast<unsigned>(error), " in ", what));
}

IceTEnum icetStrategyEnum(IcetSingleImage s) {
    return s == IcetSingleImage::RadixK ? ICET_SINGLE_IMAGE_STRATEGY_RADIXK
                                        : ICET_SINGLE_IMAGE_STRATEGY_BSWAP;
}

// IceT's timers read after each frame, in the order of kPhaseNames.
constexpr IceTEnum kPhaseEnums[] = {ICET_BLEND_TIME, ICET_COMPRESS_TIME, ICET_COLLECT_TIME,
                                    ICET_COMPOSITE_TIME, ICET_TOTAL_DRAW_TIME};
constexpr const char* kPhaseNames[] = {"blend", "compress", "collect", "composite", "total"};
constexpr int kNumPhases = 5;

// One strategy measured on an IceT context that is already set up.
IcetRun measure(MPI_Comm comm, const Frame& mine, IcetSingleImage strategy, int frames,
                int warmup) {
    int rank = 0, size = 1;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);

    icetSingleImageStrategy(icetStrategyEnum(strategy));
    checkIcet("icetSingleImageStrategy");

    // IceT's viewport is (x, y, width, height) with y counted from the first row of the
    // buffer; Frame rows run top down, and since the blend is per pixel and the result
    // comes back in the same layout, no flip is needed in either direction.
    Rect a = mine.active.intersect({0, 0, mine.width, mine.height});
    IceTInt valid[4] = {a.x0, a.y0, a.width(), a.height()};
    const IceTDouble identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    const IceTFloat transparent[4] = {0.0f, 0.0f, 0.0f, 0.0f};

    IcetRun run;
    run.supported = true;
    run.used = strategy;
    std::vector<double> phaseFrames[kNumPhases];
    double bytesSum = 0.0, bytesMax = 0.0;
    IceTImage image = icetImageNull();
    for (int f = 0; f < warmup + frames; ++f) {
        MPI_Barrier(comm);
        double t0 = MPI_Wtime();
        image =
            icetCompositeImage(mine.color.data(), nullptr, valid, identity, identity, transparent);
        double local = (MPI_Wtime() - t0) * 1e3;
        checkIcet("icetCompositeImage");
        if (f < warmup) continue;

        // Slowest rank's wall time and IceT timers (seconds → ms); bytes summed and maxed.
        double mine_[kNumPhases + 1];
        mine_[0] = local;
        for (int p = 0; p < kNumPhases; ++p) {
            IceTDouble t = 0.0;
            icetGetDoublev(kPhaseEnums[p], &t);
            mine_[p + 1] = t * 1e3;
        }
        double slowest[kNumPhases + 1];
        MPI_Allreduce(mine_, slowest, kNumPhases + 1, MPI_DOUBLE, MPI_MAX, comm);
        run.frameMs.push_back(slowest[0]);
        for (int p = 0; p < kNumPhases; ++p) phaseFrames[p].push_back(slowest[p + 1]);

        IceTInt sent = 0;
        icetGetIntegerv(ICET_BYTES_SENT, &sent);
        double bytes = static_cast<double>(sent), total = 0.0, most = 0.0;
        MPI_Allreduce(&bytes, &total, 1, MPI_DOUBLE, MPI_SUM, comm);
        MPI_Allreduce(&bytes, &most, 1, MPI_DOUBLE, MPI_MAX, comm);
        bytesSum += total / size;
        bytesMax += most;
    }
    run.medianMs = median(run.frameMs);
    if (frames > 0) {
        run.bytesSentPerRank = bytesSum / frames;
        run.bytesSentMaxRank = bytesMax / frames;
    }
    for (int p = 0; p < kNumPhases; ++p) run.phases[kPhaseNames[p]] = median(phaseFrames[p]);

    // The last frame's image stays valid until the next IceT frame: copy it out on the
    // display rank (outside the timing).
    if (rank == 0 && !icetImageIsNull(image)) {
        KDSWAP_CHECK_EQ(static_cast<int>(icetImageGetWidth(image)), mine.width);
        KDSWAP_CHECK_EQ(static_cast<int>(icetImageGetHeight(image)), mine.height);
        Frame& out = run.result;
        out.format = mine.format;
        out.width = mine.width;
        out.height = mine.height;
        out.active = {0, 0, mine.width, mine.height};
        out.color.resize(mine.color.size());
        if (mine.format == PixelFormat::Rgba8)
            icetImageCopyColorub(image, out.color.data(), ICET_IMAGE_COLOR_RGBA_UBYTE);
        else
            icetImageCopyColorf(image, reinterpret_cast<IceTFloat*>(out.color.data()),
                                ICET_IMAGE_COLOR_RGBA_FLOAT);
        checkIcet("icetImageCopyColor");
    }
    return run;
}

}  // namespace

const char* icetSingleImageName(IcetSingleImage s) {
    switch (s) {
        case IcetSingleImage::BinarySwap:
            return "bswap";
        case IcetSingleImage::RadixK:
            return "radixk";
        case IcetSingleImage::Best:
            return "best";
    }
    return "?";
}

IcetRun runIcet(MPI_Comm comm, const Frame& mine, const std::vector<int>& order,
                IcetSingleImage strategy, int frames, int warmup) {
    if (mine.format == PixelFormat::Rgba16f) {
        IcetRun run;
        run.unsupportedReason = "IceT has no half-float colour format (rgba8 and rgba32f only)";
        return run;
    }
    int rank = 0, size = 1;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);

    // Arguments every rank checks alike, so all abort or none.
    KDSWAP_CHECK_EQ(static_cast<int>(order.size()), size);
    std::vector<int> sorted = order;
    std::sort(sorted.begin(), sorted.end());
    for (int i = 0; i < size; ++i) KDSWAP_CHECK_EQ(sorted[i], i);
    KDSWAP_CHECK(mine.width > 0 && mine.height > 0);
    KDSWAP_CHECK_EQ(mine.color.size(), static_cast<std::size_t>(mine.width) * mine.height *
                                           bytesPerPixel(mine.format));
    KDSWAP_CHECK(frames >= 0 && warmup >= 0);
    // Every rank must agree on the frame size and format (IceT would misread buffers).
    int shape[3] = {mine.width, mine.height, static_cast<int>(mine.format)};
    int lo[3], hi[3];
    MPI_Allreduce(shape, lo, 3, MPI_INT, MPI_MIN, comm);
    MPI_Allreduce(shape, hi, 3, MPI_INT, MPI_MAX, comm);
    for (int i = 0; i < 3; ++i) KDSWAP_CHECK_EQ(lo[i], hi[i]);

    IceTCommunicator icetComm = icetCreateMPICommunicator(comm);
    IceTContext context = icetCreateContext(icetComm);
    // Errors only, from rank 0: IceT's warnings would interleave with the benchmark table.
    icetDiagnostics(ICET_DIAG_ERRORS | ICET_DIAG_ROOT_NODE);

    icetSetColorFormat(mine.format == PixelFormat::Rgba8 ? ICET_IMAGE_COLOR_RGBA_UBYTE
                                                         : ICET_IMAGE_COLOR_RGBA_FLOAT);
    icetSetDepthFormat(ICET_IMAGE_DEPTH_NONE);  // ordered blending needs no depth
    icetCompositeMode(ICET_COMPOSITE_MODE_BLEND);
    icetResetTiles();
    icetAddTile(0, 0, mine.width, mine.height, 0);
    icetPhysicalRenderSize(mine.width, mine.height);
    icetStrategy(ICET_STRATEGY_SEQUENTIAL);
    icetEnable(ICET_ORDERED_COMPOSITE);
    icetCompositeOrder(order.data());  // order[0] is the front image
    icetDisable(ICET_FLOATING_VIEWPORT);
    icetDisable(ICET_CORRECT_COLORED_BACKGROUND);
    // No bounding vertices are set: IceT then takes every image to cover the whole tile and
    // culls nothing; the valid-pixels viewport alone says where each image has pixels.
    checkIcet("context setup");

    IcetRun run;
    if (strategy == IcetSingleImage::Best) {
        IcetRun bswap = measure(comm, mine, IcetSingleImage::BinarySwap, frames, warmup);
        IcetRun radixk = measure(comm, mine, IcetSingleImage::RadixK, frames, warmup);
        // medianMs is the same on every rank (built from allreduced times), so all agree.
        run = radixk.medianMs < bswap.medianMs ? std::move(radixk) : std::move(bswap);
    } else {
        run = measure(comm, mine, strategy, frames, warmup);
    }

    icetDestroyContext(context);
    icetDestroyMPICommunicator(icetComm);
    return run;
}

}  // namespace kdswap::comp
