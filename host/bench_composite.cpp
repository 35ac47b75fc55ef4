// `kdswap bench composite`: every rank holds one image (k-d brick footprints for a camera,
// full-screen, or images dumped by `kdswap render --dump-images`) and all ranks composite all
// of them with each chosen strategy; rank 0 prints a table and optionally writes JSON.
//
// A frame: barrier; the rank's image is copied into the working buffer (untimed); composite;
// gather onto rank 0. Frame time = the slowest rank's composite + gather. Per-phase times are
// the slowest rank's, per frame; reported figures are medians over frames (p95 for the total).
//
// The ideal (docs/PERFORMANCE.md): binary swap on dense images with this run's measured
// latency L and bandwidth B (ping-pong between ranks 0 and 1) and blend rate R (the kernel of
// the chosen --op on one core), for P ranks, Q = 2^⌊log2 P⌋, n = W·H pixels of b bytes:
//   ideal = [P > Q]·(L + n·b/B + n/R)                         fold
//         + Σ_{r=1..log2 Q} (L + (n/2^r)·b/B + (n/2^r)/R)      swap rounds
//         + L + n·b·(Q − 1)/Q / B                              gather onto rank 0
#include "host/bench_composite.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>

#include "compositor/agreement.h"
#include "compositor/blend_rate.h"
#include "compositor/compositor.h"
#include "compositor/frame_convert.h"
#include "compositor/gather.h"
#include "compositor/pixel_kernels.h"
#include "compositor/strategies.h"
#include "host/bench_input.h"
#include "session/mpi_runtime.h"
#include "src/clock.h"
#include "src/json_fields.h"
#include "src/kd_tree.h"
#include "src/log.h"
#include "src/parse.h"
#include "src/statistics.h"
#ifdef KDSWAP_WITH_ICET
#include "compositor/icet/icet_compositor.h"
#endif

namespace kdswap::host {
namespace {

using Json = nlohmann::json;
using namespace kdswap::comp;
using bench::BenchInput;
using bench::BenchOptions;
using bench::makeInput;

double now() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }

PixelFormat parseFormat(const std::string& s) {
    if (s == "rgba8") return PixelFormat::Rgba8;
    if (s == "rgba16f") return PixelFormat::Rgba16f;
    if (s == "rgba32f") return PixelFormat::Rgba32f;
    throw Error(fmt("--format '", s, "': expected rgba8, rgba16f or rgba32f"));
}

BlendOp parseOp(const std::string& s) {
    if (const std::optional<BlendOp> op = parseBlendOp(s)) return *op;
    throw Error(fmt("--op '", s, "': expected over, max, min or sum"));
}

std::vector<Strategy> parseStrategies(const std::string& s) {
    if (s == "binary-swap") return {Strategy::BinarySwap};
    if (s == "binary-swap-23") return {Strategy::BinarySwap23};
    if (s == "radix-k") return {Strategy::RadixK};
    if (s == "direct-send") return {Strategy::DirectSend};
    if (s == "all")
        return {Strategy::BinarySwap, Strategy::BinarySwap23, Strategy::RadixK,
                Strategy::DirectSend};
    throw Error(fmt("--strategy '", s,
                    "': expected binary-swap, binary-swap-23, radix-k, direct-send or all"));
}

// The rounds a frame's composite can have (index 0: the fold; 2^15 ranks after it).
constexpr int kMaxRounds = 16;
enum RoundPath { kInPlace = 1, kByMessage = 2 };  // or'ed over the ranks of a round

struct Result {
    std::string name;
    std::vector<double> frameMs;
    // Per round index: the slowest rank's ms in each timed frame, and the paths its ranks took.
    std::array<std::vector<double>, kMaxRounds> roundMs;
    std::array<int, kMaxRounds> roundPaths{};
    double medianMs = 0, p95Ms = 0, bytesPerRank = 0;
    Json phases;
    bool checked = false, checkPassed = true;
    double checkError = 0, checkBound = 0;
};

// "in place", "messages", or "mixed" (some ranks of the round in place, some by messages).
const char* roundPathName(int paths) {
    return paths == kInPlace ? "in place" : paths == kByMessage ? "messages" : "mixed";
}

// How far --check lets a composite lie from the serial reference of the same `layers` (front
// first, cleared outside their active rectangles), in float units: both lie within the bound
// that tests/compositor/strategies_test.cpp derives from the exact composite, so twice that.
//  - over: 2r·(P − 1), r the rounding of one over (rgba8 0.5/255, rgba16f 2^−12 + 3u,
//    rgba32f 3u; u = 2^−24);
//  - max, min, and sum in rgba8 (saturating): 0, exact;
//  - sum in float: (P − 1)·(ρ·S + η)/(1 − (P − 1)·ρ), S the largest Σ|x| of a channel over the
//    layers, ρ = 2^−24, η = 0 (rgba32f) or ρ = 2^−11, η = 2^−25 (rgba16f).
double checkBound(BlendOp op, PixelFormat format, const std::vector<Frame>& layers, bool half) {
    const int additions = std::max(0, static_cast<int>(layers.size()) - 1);
    half = half && format == PixelFormat::Rgba32f;  // --half-messages rounds rgba32f only
    if ((op == BlendOp::Max || op == BlendOp::Min) && !half) return 0.0;
    if (op == BlendOp::Over) {
        const double r = format == PixelFormat::Rgba8             ? 0.5 / 255
                         : format == PixelFormat::Rgba16f || half ? 1.0 / 4096 + 3.0 / (1 << 24)
                                                                  : 3.0 / (1 << 24);
        return 2 * 2 * r * std::max(1, additions);
    }
    if (format == PixelFormat::Rgba8) return 0.0;
    std::vector<double> absSum;
    for (const Frame& layer : layers) {
        const Image image = toImage(layer);
        const glm::vec4* p = image.rgba();
        absSum.resize(4 * static_cast<std::size_t>(image.width()) * image.height(), 0.0);
        for (std::size_t i = 0; i < absSum.size(); ++i) absSum[i] += std::abs(p[i / 4][i % 4]);
    }
    const double S = absSum.empty() ? 0.0 : *std::max_element(absSum.begin(), absSum.end());
    // Half messages: one rounding survives a max/min; a sum's every addition rounds one input.
    if (op == BlendOp::Max || op == BlendOp::Min) return 2 * (S / 2048 + 1.0 / (1 << 25));
    const double rho = half                             ? 1.0 / 2048 + 1.0 / (1 << 24)
                       : format == PixelFormat::Rgba32f ? 1.0 / (1 << 24)
                                                        : 1.0 / 2048;
    const double eta = format == PixelFormat::Rgba32f && !half ? 0.0 : 1.0 / (1 << 25);
    return 2 * additions * (rho * S + eta) / (1.0 - additions * rho);
}

// Max channel difference of two frames of the same format, in float.
// NaN counts as infinite.
double maxDifference(const Frame& a, const Frame& b) {
    const Image fa = toImage(a), fb = toImage(b);
    const std::size_t n = static_cast<std::size_t>(fa.width()) * fa.height();
    double worst = 0.0;
    for (std::size_t i = 0; i < n; ++i)
        for (int c = 0; c < 4; ++c) {
            const double d = std::abs(double(fa.rgba()[i][c]) - double(fb.rgba()[i][c]));
            if (!(d <= worst)) worst = std::isnan(d) ? HUGE_VAL : d;
        }
    return worst;
}

// The constants of the ideal time: a message's latency and bandwidth (ping-pong between ranks
// 0 and 1, best of the repetitions), the blend kernel's rate.
struct Links {
    double latency = 0.0, bandwidth = 1e30, blendRate = 0.0;
    double idealMs = 0.0;  // binary swap and the gather at these rates, dense frames
};

// 2. The links, and the ideal binary swap they give.
Links measureLinks(const BenchOptions& o, const Communicator& comm, PixelFormat format,
                   BlendOp op) {
    const int P = comm.size(), me = comm.rank();
    Links l;
    if (P >= 2) {
        std::vector<char> buf(4 << 20);
        auto pingPong = [&](std::size_t bytes, int reps) {
            double best = 1e30;
            for (int rep = 0; rep < reps; ++rep) {
                comm.barrier();
                const double t = now();
                if (me == 0) {
                    comm.send(buf.data(), bytes, 1, 1);
                    comm.recv(buf.data(), bytes, 1, 2);
                } else if (me == 1) {
                    comm.recv(buf.data(), bytes, 0, 1);
                    comm.send(buf.data(), bytes, 0, 2);
                }
                best = std::min(best, (now() - t) / 2);
            }
            comm.broadcast(&best, sizeof best, 0);
            return best;
        };
        l.latency = pingPong(8, 50);
        l.bandwidth = buf.size() / std::max(pingPong(buf.size(), 8) - l.latency, 1e-9);
    }
    l.blendRate = measureBlendRate(format, o.depth, 1 << 18, op);
    const double n = double(o.width) * o.height;
    const double b = double(bytesPerPixel(format) + (o.depth ? 4 : 0));
    int Q = 1;
    while (Q * 2 <= P) Q *= 2;
    double ideal = 0.0;
    if (P > Q) ideal += l.latency + n * b / l.bandwidth + n / l.blendRate;
    for (int r = 1; (1 << r) <= Q; ++r)
        ideal += l.latency + (n / (1 << r)) * b / l.bandwidth + (n / (1 << r)) / l.blendRate;
    if (Q > 1) ideal += l.latency + n * b * (Q - 1) / Q / l.bandwidth;
    l.idealMs = 1e3 * ideal;
    return l;
}

// The frames one strategy composites: `work` (rank 0's doubles as the display frame, the
// gather assembles it in place) refilled from the input before each composite, once nobody
// reads it any more (partners read it in place).
struct Workspace {
    const BenchInput& in;
    Frame& work;
    SharedFrames* shared;

    void refill(const Communicator& comm) const {
        comm.barrier();
        std::copy(in.original.color.begin(), in.original.color.end(), work.color.begin());
        std::copy(in.original.depth.begin(), in.original.depth.end(), work.depth.begin());
        work.active = in.original.active;
        if (shared) shared->sync();
        comm.barrier();
    }
};

CompositeOptions compositeOptions(const BenchOptions& o, Strategy s, BlendOp op,
                                  const SharedFrames* shared) {
    CompositeOptions co;
    co.strategy = s;
    co.op = op;
    co.radixK = o.radixK;
    co.activeRects = o.activeRects;
    co.rle = o.rle;
    co.lz4 = o.lz4;
    co.bandBytes = static_cast<long long>(o.bandKib) << 10;
    co.shared = shared;
    co.halfMessages = o.halfMessages;
    co.deliverTo = shared ? 0 : -1;
    return co;
}

// 3. One strategy: one warm-up frame, then the timed ones; each figure is the slowest rank's.
Result timeStrategy(const BenchOptions& o, const Communicator& comm, const Workspace& ws,
                    const CompositeOptions& co) {
    Result res;
    res.name = strategyName(co.strategy);
    if (co.strategy == Strategy::RadixK) res.name += fmt(" k=", o.radixK);
    std::vector<double> blend, encode, communicate, gather, bytes;
    for (int f = -1; f < o.frames; ++f) {
        ws.refill(comm);
        CompositeStats st;
        const double t0 = now();
        const CompositeResult mine = composite(comm, ws.work, ws.in.order, ws.in.folds, co, &st);
        const double t1 = now();
        gatherInPlace(comm, 0, mine, ws.work, ws.shared, o.halfMessages);
        const double t2 = now();
        double worst[6] = {t2 - t0,          st.blendSeconds,
                           st.encodeSeconds, st.totalSeconds - st.blendSeconds - st.encodeSeconds,
                           t2 - t1,          double(st.bytesSent)};
        comm.allMax(worst, 6);
        // Each round's slowest rank, and the paths its ranks took (or'ed).
        double slowest[kMaxRounds];
        std::uint8_t paths[kMaxRounds] = {};
        std::fill(std::begin(slowest), std::end(slowest), -1.0);
        for (const RoundRecord& r : st.roundLog) {
            KDSWAP_CHECK(r.index >= 0 && r.index < kMaxRounds);
            slowest[r.index] = r.seconds;
            paths[r.index] = r.inPlace ? kInPlace : kByMessage;
        }
        comm.allMax(slowest, kMaxRounds);
        comm.allOr(paths, kMaxRounds);
        if (f < 0) continue;
        for (int r = 0; r < kMaxRounds; ++r) {
            if (slowest[r] < 0) continue;
            res.roundMs[r].push_back(1e3 * slowest[r]);
            res.roundPaths[r] |= paths[r];
        }
        res.frameMs.push_back(1e3 * worst[0]);
        blend.push_back(1e3 * worst[1]), encode.push_back(1e3 * worst[2]);
        communicate.push_back(1e3 * worst[3]), gather.push_back(1e3 * worst[4]);
        bytes.push_back(worst[5]);
    }
    res.medianMs = median(res.frameMs);
    res.p95Ms = percentile(res.frameMs, 0.95);
    res.bytesPerRank = median(bytes);
    res.phases = {{"blend", median(blend)},
                  {"encode", median(encode)},
                  {"communicate", median(communicate)},
                  {"gather", median(gather)}};
    return res;
}

// --check: one more composite against the serial reference of every rank's image (on rank 0,
// kept in `serialReference` for IceT's check); the verdict goes to every rank.
void checkStrategy(const BenchOptions& o, const Communicator& comm, const Workspace& ws,
                   const CompositeOptions& co, Result& res, Frame& serialReference) {
    const int P = comm.size(), me = comm.rank();
    ws.refill(comm);
    gatherInPlace(comm, 0, composite(comm, ws.work, ws.in.order, ws.in.folds, co), ws.work,
                  ws.shared, o.halfMessages);
    const Frame& out = ws.work;  // the frame, on rank 0
    Frame clean = ws.in.original;
    clearOutsideActive(clean);
    std::vector<std::uint8_t> colours(me == 0 ? clean.color.size() * P : 0);
    std::vector<float> depths(me == 0 ? clean.depth.size() * P : 0);
    comm.gather(clean.color.data(), clean.color.size(), colours.data(), 0);
    if (o.depth) comm.gather(clean.depth.data(), clean.depth.size() * 4, depths.data(), 0);
    if (me == 0) {
        std::vector<Frame> layers;
        for (int r : ws.in.order) {
            Frame l = clean;
            std::copy_n(colours.data() + r * clean.color.size(), clean.color.size(),
                        l.color.data());
            if (o.depth)
                std::copy_n(depths.data() + r * clean.depth.size(), clean.depth.size(),
                            l.depth.data());
            layers.push_back(std::move(l));
        }
        serialReference = compositeSerial(layers, co.op);
        res.checked = true;
        res.checkBound = checkBound(co.op, clean.format, layers, o.halfMessages);
        res.checkError = maxDifference(out, serialReference);
        res.checkPassed =
            res.checkError <= res.checkBound && (!o.depth || out.depth == serialReference.depth);
    }
    int ok = res.checkPassed ? 1 : 0;
    comm.broadcast(&ok, sizeof ok, 0);
    res.checkPassed = ok != 0;
}

// IceT on the same frames (--vs-icet), held to the same reference with --check.
struct IcetOutcome {
    Json json;  // null when IceT did not run
    double medianMs = 0.0;
    bool failed = false;
};

// 4. --vs-icet: IceT's single-image composite of the same frames in the same order.
IcetOutcome compareWithIcet(const BenchOptions& o, const Communicator& comm, const BenchInput& in,
                            const Frame& serialReference) {
    IcetOutcome outcome;
#ifdef KDSWAP_WITH_ICET
    if (!o.vsIcet) return outcome;
    const int P = comm.size(), me = comm.rank();
    const IcetRun icet =
        runIcet(comm.handle(), in.original, in.order, IcetSingleImage::Best, o.frames);
    if (!icet.supported) {
        if (me == 0) logWarning(fmt("--vs-icet: ", icet.unsupportedReason));
        return outcome;
    }
    outcome.medianMs = icet.medianMs;
    outcome.json = {{"median_ms", icet.medianMs},
                    {"bytes_per_rank", icet.bytesSentMaxRank},
                    {"strategy", icetSingleImageName(icet.used)},
                    {"phases", icet.phases}};
    // --check holds IceT to the same reference. IceT's 8-bit blend truncates, so each of its
    // P − 1 blends may be up to 1/255 low, plus the exact composite's rounding
    // (tests/compositor/icet derive the same bound); float: 2·3u per blend.
    int ok = 1;
    if (o.check && me == 0 && !serialReference.color.empty()) {
        const double bound = in.original.format == PixelFormat::Rgba8
                                 ? (std::max(1, P - 1) + 0.5) / 255.0
                                 : 2 * 2 * 3.0 / (1 << 24) * std::max(1, P - 1);
        const double error = maxDifference(icet.result, serialReference);
        ok = error <= bound ? 1 : 0;
        outcome.json["check"] = {{"passed", ok != 0}, {"max_error", error}, {"bound", bound}};
        if (!ok)
            logError(fmt("--check: IceT differs from the serial reference by ", error, " (bound ",
                         bound, ")"));
    }
    comm.broadcast(&ok, sizeof ok, 0);
    outcome.failed = !ok;
#else
    (void)o, (void)comm, (void)in, (void)serialReference;
#endif
    return outcome;
}

// "fold 0.12 ms, round 1 in place 2.10 ms, round 2 messages 9.80 ms".
std::string roundsLine(const Result& r) {
    std::string rounds;
    for (int k = 0; k < kMaxRounds; ++k)
        if (!r.roundMs[k].empty())
            rounds += fmt(rounds.empty() ? "" : ", ", k == 0 ? "fold" : fmt("round ", k), " ",
                          roundPathName(r.roundPaths[k]), " ",
                          fmt(std::round(median(r.roundMs[k]) * 1000) / 1000), " ms");
    return rounds;
}

Json resultJson(const BenchOptions& o, const Result& r, const Links& links, BlendOp op, int ranks,
                const SharedFrames* shared, const IcetOutcome& icet) {
    Json j = {{"median_ms", r.medianMs},
              {"p95_ms", r.p95Ms},
              {"bytes_per_rank", r.bytesPerRank},
              {"ideal_ms", links.idealMs},
              {"phases", r.phases},
              {"frame_ms", r.frameMs},
              {"strategy", r.name},
              {"ranks", ranks},
              {"width", o.width},
              {"height", o.height},
              {"format", o.format},
              {"op", blendOpName(op)},
              {"depth", o.depth},
              {"fill", o.from.empty() ? o.fill : "from"},
              {"latency_us", links.latency * 1e6},
              {"bandwidth_gbs", links.bandwidth / 1e9},
              {"blend_mpix_s", links.blendRate / 1e6},
              {"shared", shared ? shared->localCount() : 0},
              {"half_messages", o.halfMessages}};
    if (r.checked) j["check"] = {{"passed", r.checkPassed}, {"error", r.checkError}};
    Json rounds = Json::array();
    for (int k = 0; k < kMaxRounds; ++k)
        if (!r.roundMs[k].empty())
            rounds.push_back({{"index", k},
                              {"path", roundPathName(r.roundPaths[k])},
                              {"median_ms", median(r.roundMs[k])}});
    j["rounds"] = rounds;
    if (!icet.json.is_null()) {
        j["icet"] = icet.json;
        j["ratio_vs_icet"] = r.medianMs / icet.medianMs;
    }
    return j;
}

// 5. The table on stdout and --json, on rank 0; the exit code (a failed check: 1) on every rank.
int report(const BenchOptions& o, const Communicator& comm, const std::vector<Result>& results,
           const Links& links, BlendOp op, const SharedFrames* shared, const IcetOutcome& icet) {
    const int P = comm.size();
    int exitCode = icet.failed ? 1 : 0;
    if (comm.rank() == 0) {
        std::printf(
            "kdswap bench composite: P=%d %dx%d %s%s op=%s fill=%s active-rects=%d rle=%d "
            "lz4=%d half-messages=%d frames=%d kernel=%s shared=%s\n",
            P, o.width, o.height, o.format.c_str(), o.depth ? "+depth" : "", blendOpName(op),
            o.from.empty() ? o.fill.c_str() : o.from.c_str(), o.activeRects, o.rle, o.lz4,
            o.halfMessages, o.frames, blendKernelName(),
            shared ? fmt(shared->localCount(), "/", P, " ranks on this node").c_str() : "off");
        std::printf("ping-pong: latency %.2f us, bandwidth %.2f GB/s; blend %.0f Mpix/s\n",
                    links.latency * 1e6, links.bandwidth / 1e9, links.blendRate / 1e6);
        std::printf("%-16s %9s %9s %12s %8s %8s %8s %8s %9s\n", "strategy", "median_ms", "p95_ms",
                    "bytes/rank", "blend", "encode", "comm", "gather", "ideal_ms");
        for (const Result& r : results) {
            std::printf("%-16s %9.3f %9.3f %12.0f %8.3f %8.3f %8.3f %8.3f %9.3f%s\n",
                        r.name.c_str(), r.medianMs, r.p95Ms, r.bytesPerRank,
                        r.phases["blend"].get<double>(), r.phases["encode"].get<double>(),
                        r.phases["communicate"].get<double>(), r.phases["gather"].get<double>(),
                        links.idealMs,
                        r.checked ? (r.checkPassed ? "  check ok" : "  CHECK FAILED") : "");
            std::printf("%-16s %s (median of the slowest rank)\n", "", roundsLine(r).c_str());
            if (icet.medianMs > 0)
                std::printf("%-16s kdswap/IceT %.2f%s\n", "", r.medianMs / icet.medianMs,
                            icet.json.contains("check") ? "  (IceT check ok)" : "");
            if (r.checked && !r.checkPassed) {
                logError(fmt("--check: ", r.name, " differs from the serial reference by ",
                             r.checkError, " (bound ", r.checkBound, ")"));
                exitCode = 1;
            }
        }
        if (!o.json.empty()) {
            Json out;
            if (results.size() == 1) {
                out = resultJson(o, results[0], links, op, P, shared, icet);
            } else {
                for (const Result& r : results)
                    out[r.name] = resultJson(o, r, links, op, P, shared, icet);
            }
            std::ofstream f(o.json);
            f << out.dump(2) << "\n";
            if (!f) {
                logError(fmt("--json ", o.json, ": cannot write"));
                exitCode = 1;
            }
        }
    }
    comm.broadcast(&exitCode, sizeof exitCode, 0);
    return exitCode;
}

int benchComposite(const BenchOptions& o, const Communicator& comm) {
    const PixelFormat format = parseFormat(o.format);
    const BlendOp op = parseOp(o.op);
    const std::vector<Strategy> strategies = parseStrategies(o.strategy);
    const std::optional<BenchInput> input = makeInput(o, comm, format);
    if (!input) return 1;
    const BenchInput& in = *input;
    Frame work = in.original;
    std::unique_ptr<SharedFrames> shared;
    if (o.shared && !o.rle && !o.lz4)
        shared = std::make_unique<SharedFrames>(comm, work, o.nodeSize);
    const Links links = measureLinks(o, comm, format, op);
    const Workspace ws{in, work, shared.get()};
    std::vector<Result> results;
    Frame serialReference;  // rank 0, with --check: what every compositor must produce
    for (const Strategy s : strategies) {
        const CompositeOptions co = compositeOptions(o, s, op, shared.get());
        Result res = timeStrategy(o, comm, ws, co);
        if (o.check) checkStrategy(o, comm, ws, co, res, serialReference);
        results.push_back(std::move(res));
    }
    const IcetOutcome icet = compareWithIcet(o, comm, in, serialReference);
    return report(o, comm, results, links, op, shared.get(), icet);
}

}  // namespace

int runBench(int argc, char** argv) {
    session::MpiRuntime mpi(argc, argv);
    const int rank = mpi.world().rank();
    setLogRank(rank, rank == 0);
    BenchOptions o;
    CLI::App app{"kdswap bench: compositing benchmarks", "kdswap bench"};
    app.require_subcommand(1);
    CLI::App* c = app.add_subcommand("composite", "Time the compositing strategies");
    c->add_option("--fill", o.fill, "kd (k-d brick footprints) or dense (all pixels)");
    c->add_option("--from", o.from, "Folder of images dumped by kdswap render --dump-images");
    c->add_option("--size", o.size, "WxH, 256x256 to 4096x4096");
    c->add_option("--format", o.format, "rgba8, rgba16f or rgba32f");
    c->add_option("--op", o.op,
                  "Blend: over (premultiplied, in visibility order), max or min (MIP / MinIP: "
                  "coverage-aware, alpha 0 = empty) or sum (average numerator)");
    c->add_flag("--depth", o.depth, "Images carry depth (composited as the nearest)");
    c->add_option("--strategy", o.strategy,
                  "binary-swap, binary-swap-23, radix-k, direct-send or all");
    c->add_option("--radix-k", o.radixK, "k for radix-k (2 or more)");
    c->add_flag("--active-rects,!--no-active-rects", o.activeRects,
                "Only active rectangles travel (default on)");
    c->add_flag("--rle", o.rle, "Run-length encode transparent runs");
    c->add_flag("--lz4", o.lz4, "lz4-compress every message");
    c->add_flag("--shared,!--no-shared", o.shared,
                "Ranks on one node read each other's frames in place (default on; off with "
                "--rle or --lz4, which are message encodings)");
    c->add_flag("--half-messages", o.halfMessages,
                "rgba32f: pixel messages (rounds not read in place) carry half-float colours");
    c->add_option("--node-size", o.nodeSize,
                  "With --shared: pretend nodes of N consecutive ranks, messages between them "
                  "(a cluster's placement on one machine)");
    c->add_option("--band-kib", o.bandKib,
                  "Message rounds: raw pixels travel in up to 4 bands of rows of at least N KiB, "
                  "each blended while the next arrive (default 256; a large N: whole messages)");
    c->add_option("--frames", o.frames, "Timed frames (after one warm-up)");
    c->add_option("--json", o.json, "Write the results as JSON to FILE");
    c->add_option("--camera", o.camera, "Azimuth,elevation in degrees from the reset camera");
    c->add_option("--volume-dims", o.volumeDims, "Volume dims X,Y,Z of the k-d decomposition");
    c->add_flag("--check", o.check, "Check one composite against the serial reference");
    c->add_flag("--vs-icet", o.vsIcet, "Also composite with IceT and print kdswap/IceT");
    int code = 0;
    try {
        try {
            app.parse(argc - 1, argv + 1);
        } catch (const CLI::ParseError& e) {
            if (e.get_exit_code() == 0) {
                if (rank == 0) std::printf("%s", app.help().c_str());
                return 0;
            }
            throw Error(fmt("kdswap bench: ", e.what()));
        }
        const auto x = o.size.find_first_of("xX");
        if (x == std::string::npos) throw Error(fmt("--size '", o.size, "': expected WxH"));
        o.width = parseInt(o.size.substr(0, x), "--size", "WxH from 1 to 4096");
        o.height = parseInt(o.size.substr(x + 1), "--size", "WxH from 1 to 4096");
        if (o.width < 1 || o.height < 1 || o.width > 4096 || o.height > 4096)
            throw Error(fmt("--size '", o.size, "': expected WxH from 1 to 4096"));
        if (o.radixK < 2) throw Error(fmt("--radix-k ", o.radixK, ": expected 2 or more"));
        if (o.frames < 1) throw Error(fmt("--frames ", o.frames, ": expected 1 or more"));
        if (o.bandKib < 1) throw Error(fmt("--band-kib ", o.bandKib, ": expected 1 or more"));
        if (o.nodeSize < 0)
            throw Error(
                fmt("--node-size ", o.nodeSize, ": expected 1 or more (0: the real nodes)"));
        if (o.vsIcet && parseOp(o.op) != BlendOp::Over)
            throw Error(fmt("--vs-icet: IceT composites with over only, not --op ", o.op));
#ifndef KDSWAP_WITH_ICET
        if (o.vsIcet)
            throw Error(
                "--vs-icet: this kdswap was built without IceT "
                "(configure with -DKDSWAP_WITH_ICET=ON)");
#endif
        code = benchComposite(o, mpi.world());
    } catch (const Error& e) {
        // Every rank parses the same arguments and flags, so every rank fails alike here, and
        // one of them says so; a failure one rank alone can have (its input) is agreed in
        // makeInput.
        if (rank == 0) logError(e.what());
        code = 1;
    }
    return code;
}

}  // namespace kdswap::host
