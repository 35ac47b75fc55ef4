// IceT as the reference compositor for `kdswap bench composite --vs-icet`: composites the same
// Frame every rank holds with IceT's ordered blend (binary swap or radix-k), in the same
// process run and on the same communicator as kdswap's own strategies, and reports IceT's
// frame times, its own per-phase timers and its bytes sent. Built only with
// -DKDSWAP_WITH_ICET=ON (Debian's paraview-dev: IceT 2.2 inside ParaView 5.11), which defines
// KDSWAP_WITH_ICET=1 for host/bench_composite.cpp, its one user. No IceT type appears here.
#pragma once

#include <mpi.h>

#include <map>
#include <string>
#include <vector>

#include "compositor/frame.h"

namespace kdswap::comp {

// IceT's single-image strategies (ICET_SINGLE_IMAGE_STRATEGY_BSWAP and _RADIXK, radix-k with
// IceT's default magic k = 8), or both run one after the other keeping the faster (by median
// frame time): the IceT figures are that best-of.
enum class IcetSingleImage { BinarySwap, RadixK, Best };

const char* icetSingleImageName(IcetSingleImage s);  // "bswap", "radixk", "best"

struct IcetRun {
    bool supported = false;         // false for rgba16f (IceT has no half colour format)
    std::string unsupportedReason;  // one line when !supported
    IcetSingleImage used = IcetSingleImage::BinarySwap;  // the strategy measured (Best resolved)
    std::vector<double> frameMs;  // per timed frame: wall ms, the slowest rank, all ranks alike
    double medianMs = 0.0;        // median of frameMs
    // ICET_BYTES_SENT a frame (every send, the final collect onto rank 0 included), mean
    // over ranks and frames.
    double bytesSentPerRank = 0.0;
    double bytesSentMaxRank = 0.0;  // the same, the busiest rank (mean over frames)
    // IceT's own timers, ms a frame: the median over frames of the slowest rank. Keys:
    // "blend" (ICET_BLEND_TIME), "compress" (ICET_COMPRESS_TIME: run-length encode and
    // decode), "collect" (ICET_COLLECT_TIME: gather onto the display rank), "composite"
    // (ICET_COMPOSITE_TIME: everything after the input buffer is taken, blend, compress and
    // communication included), "total" (ICET_TOTAL_DRAW_TIME).
    std::map<std::string, double> phases;
    // On rank 0 of `comm`: the composited full frame in mine.format (row 0 at the top like
    // every Frame, active = the whole frame, no depth); elsewhere empty (width 0).
    Frame result;
};

// Composites `mine` (this rank's image, premultiplied, meaningful inside mine.active) over all
// ranks of `comm` in visibility order with IceT: ICET_COMPOSITE_MODE_BLEND, ICET_ORDERED_COMPOSITE
// with icetCompositeOrder(order), transparent background, one tile covering the whole frame
// displayed on rank 0, ICET_STRATEGY_SEQUENTIAL with the chosen single-image strategy, and
// mine.active passed as IceT's valid-pixels viewport (IceT reads nothing outside it and run-
// length encodes the rest as background). IceT blends premultiplied front over back,
// C = Cf + (1 − αf)·Cb, the same operator as comp::compositeSerial: with rgba32f the results
// agree to float rounding; with rgba8 IceT's 8-bit integer blend adds its own rounding at
// each blend (tests/compositor/icet derives the bound).
//  - `order[i]` is the comm rank at visibility position i, front first, a permutation of
//    0..size−1, the same on every rank.
//  - Every rank passes images of the same size and format. Depth, if present, is ignored
//    (ordered blending needs none).
//  - It runs `warmup` untimed frames, then `frames` timed ones; each timed frame starts after
//    a barrier and ends when icetCompositeImage returns (final gather onto rank 0 included);
//    the frame time is the maximum over ranks. With Best it does all of that per strategy.
//  - IceT's other defaults stay as they are (image interlacing, radix-k's magic k).
//  - An IceT context is created on `comm` and destroyed before returning; collective over comm.
// Unsupported formats return supported = false on every rank without communicating. Bad
// arguments (order not a permutation, sizes that differ) abort through KDSWAP_CHECK; an IceT
// error reported by icetGetError aborts with its code.
IcetRun runIcet(MPI_Comm comm, const Frame& mine, const std::vector<int>& order,
                IcetSingleImage strategy, int frames, int warmup = 1);

}  // namespace kdswap::comp
