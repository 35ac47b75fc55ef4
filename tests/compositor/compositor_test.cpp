// Compositor tests on synthetic images with no GL (IceT PreRender.c style), in the renderer's
// configuration: float RGBA layers (Image) composited as rgba32f frames by binary swap with
// k-d style folds, over messages, in a shared window, and in pretend two-rank nodes (mixed
// rounds), then gathered onto a root, with or without a host that holds no piece. Every rank runs
// every test and takes part in every collective whatever its own checks found, so a failure on
// one rank never leaves another blocked (no ASSERT before a collective).
//
// Inputs are random premultiplied layers regenerated from (case seed, rank): root rebuilds
// every rank's layer bit for bit instead of gathering it. Outside its active rectangle a layer
// holds NaN colour and depth −1 (which would win the min), so any read of it shows in the
// result.
//
// Tolerances. With u = 2^−24 and all values in [0, 1], one over C = Cf + (1 − αf)·Cb rounds
// three times (1 − αf, the product, the sum), each off by at most u·1, so r ≤ 3u per channel.
// To first order the errors of a colour channel and of alpha, summed as M = e_C + e_α,
// propagate as M ≤ e_Cf + e_αf·(Cb + 1 − αb) + Tf·(e_Cb + e_αb) ≤ M_f + M_b (Cb ≤ αb, Tf ≤ 1),
// so any bracketing of N layers is within 2r·(N − 1) = 6u·(N − 1) of the exact composite (a
// double-precision sum here), whatever the association. Serial and binary swap are compared
// with that bound against the exact result, and with each other to the issue's 1e-6 (their
// worst-case difference, 12u·(N − 1), exceeds 1e-6 from N = 3 on, but roundings of random
// data do not all line up; the observed maximum is printed).
#include "compositor/compositor.h"

#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "compositor/blend.h"
#include "compositor/frame_convert.h"
#include "compositor/gather.h"
#include "compositor/shared_frames.h"
#include "compositor/strategies.h"
#include "tests/compositor/machines.h"

namespace kdswap::comp {
namespace {

constexpr double kUnitRoundoff = 1.0 / (1 << 24);
constexpr double kIssueTolerance = 1e-6;

int worldRank() {
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    return rank;
}

int worldSize() {
    int size = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    return size;
}

int largestPowerOfTwo(int n) {
    int p = 1;
    while (p * 2 <= n) p *= 2;
    return p;
}

enum class Actives { Mixed, AllEmpty, AllFull };

struct Case {
    int width = 0, height = 0;
    bool withDepth = false;
    bool explicitFolds = false;
    Actives actives = Actives::Mixed;
    unsigned seed = 0;
};

struct Layer {
    Image image;
    Rect active;
};

// A rectangle that may be empty (sometimes with degenerate, non-zero corners), the full
// frame, or anything in between.
Rect randomActive(std::mt19937& rng, int w, int h, Actives actives) {
    if (actives == Actives::AllEmpty) return {};
    if (actives == Actives::AllFull) return {0, 0, w, h};
    std::uniform_int_distribution<int> kind(0, 9), xs(0, w), ys(0, h);
    const int k = kind(rng);
    if (k == 0) return {};
    if (k == 1) {
        const int x = xs(rng), y = ys(rng);
        return {x, y, x, std::min(h, y + 3)};  // zero width
    }
    if (k <= 3) return {0, 0, w, h};
    int x0 = xs(rng), x1 = xs(rng), y0 = ys(rng), y1 = ys(rng);
    if (x0 > x1) std::swap(x0, x1);
    if (y0 > y1) std::swap(y0, y1);
    return {x0, y0, x1, y1};
}

// Rank `rank`'s layer of case `c`: alpha in [0, 1] (with exact 0s and 1s), colour ≤ alpha,
// depth in [0, 10) or kNoDepth; poison outside the active rectangle.
Layer makeLayer(const Case& c, int rank) {
    std::mt19937 rng(c.seed * 7919u + static_cast<unsigned>(rank) * 104729u + 1u);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    Layer layer{Image(c.width, c.height, c.withDepth), {}};
    layer.active = randomActive(rng, c.width, c.height, c.actives);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int y = 0; y < c.height; ++y)
        for (int x = 0; x < c.width; ++x) {
            const bool inside = x >= layer.active.x0 && x < layer.active.x1 &&
                                y >= layer.active.y0 && y < layer.active.y1;
            if (!inside) {
                layer.image.at(x, y) = glm::vec4(nan);
                if (c.withDepth) layer.image.depthAt(x, y) = -1.0f;
                continue;
            }
            const float pick = unit(rng);
            const float a = pick < 0.1f ? 0.0f : pick < 0.2f ? 1.0f : unit(rng);
            layer.image.at(x, y) = glm::vec4(a * unit(rng), a * unit(rng), a * unit(rng), a);
            if (c.withDepth)
                layer.image.depthAt(x, y) = unit(rng) < 0.2f ? kNoDepth : 10.0f * unit(rng);
        }
    return layer;
}

// The layer as the reference sees it: transparent outside the active rectangle.
Image cleanLayer(const Case& c, int rank) {
    Layer layer = makeLayer(c, rank);
    clearOutside(viewOf(layer.image), layer.image.bounds(), layer.active);
    return std::move(layer.image);
}

// The visibility order, the same on every rank (seeded by the case only).
std::vector<int> makeOrder(const Case& c, int size) {
    std::vector<int> order(size);
    std::iota(order.begin(), order.end(), 0);
    std::mt19937 rng(c.seed * 31u + 17u);
    std::shuffle(order.begin(), order.end(), rng);
    return order;
}

// size − P disjoint pairs adjacent in `order` at random places: shuffle size − P pair tokens
// with 2P − size singles and lay them out along the order.
std::vector<std::pair<int, int>> makeFolds(const Case& c, const std::vector<int>& order) {
    const int size = static_cast<int>(order.size());
    const int pow2 = largestPowerOfTwo(size);
    std::vector<int> tokens(size - pow2, 2);
    tokens.resize(pow2, 1);
    std::mt19937 rng(c.seed * 131u + 5u);
    std::shuffle(tokens.begin(), tokens.end(), rng);
    std::vector<std::pair<int, int>> folds;
    int i = 0;
    for (int t : tokens) {
        if (t == 2) {
            // Either member may come first in the pair.
            if (rng() % 2)
                folds.emplace_back(order[i], order[i + 1]);
            else
                folds.emplace_back(order[i + 1], order[i]);
        }
        i += t;
    }
    return folds;
}

std::vector<Case> allCases() {
    std::vector<Case> cases;
    const int sizes[][2] = {{37, 23}, {64, 64}, {257, 100}, {1, 1}, {3, 40}};
    unsigned seed = 1;
    for (const auto& s : sizes)
        for (bool depth : {false, true})
            for (bool folds : {false, true})
                for (int repeat = 0; repeat < 2; ++repeat)
                    cases.push_back({s[0], s[1], depth, folds, Actives::Mixed, seed++});
    cases.push_back({37, 23, true, false, Actives::AllEmpty, seed++});
    cases.push_back({64, 64, true, true, Actives::AllFull, seed++});
    cases.push_back({257, 100, false, false, Actives::AllFull, seed++});
    return cases;
}

// How the frames travel: by message in every round, in the machine's shared window (every
// round in place, the last one into the root's frame), or in pretend nodes of two ranks
// (rounds in place inside a pair, by message between pairs).
enum class Transport { Messages, Shared, PairNodes };
constexpr Transport kTransports[] = {Transport::Messages, Transport::Shared, Transport::PairNodes};

const char* transportName(Transport t) {
    return t == Transport::Messages ? "messages" : t == Transport::Shared ? "shared" : "pair-nodes";
}

struct Outcome {
    CompositeResult result;
    CompositeStats stats;
    Rect active;
    Image gathered;  // root only
};

// The renderer's composite: the layer as an rgba32f frame, binary swap with the given folds,
// gathered in place onto rank 0.
Outcome runCase(const Case& c, const Communicator& comm, Transport transport) {
    Layer layer = makeLayer(c, comm.rank());
    const std::vector<int> order = makeOrder(c, comm.size());
    const std::vector<std::pair<int, int>> folds =
        c.explicitFolds ? makeFolds(c, order) : std::vector<std::pair<int, int>>{};
    Outcome out;
    out.active = layer.active;
    Frame frame = toFrame(layer.image, layer.active, PixelFormat::Rgba32f, c.withDepth);
    std::unique_ptr<SharedFrames> shared;
    if (transport != Transport::Messages)
        shared =
            std::make_unique<SharedFrames>(comm, frame, transport == Transport::PairNodes ? 2 : 0);
    CompositeOptions o;
    o.shared = shared.get();
    o.deliverTo = shared ? 0 : -1;
    o.bandBytes = 2048;  // message rounds in bands of rows, as a 1024² frame's would be
    out.result = composite(comm, frame, order, folds, o, &out.stats);
    gatherInPlace(comm, 0, out.result, frame, shared.get());
    comm.barrier();  // nobody reads a frame any more
    shared.reset();
    if (comm.rank() == 0) out.gathered = toImage(frame);
    return out;
}

// Largest |a − b| over RGBA; NaN counts as infinite.
double maxError(const Image& a, const Image& b) {
    if (a.width() != b.width() || a.height() != b.height())
        return std::numeric_limits<double>::infinity();
    double worst = 0.0;
    const std::size_t n = static_cast<std::size_t>(a.width()) * a.height();
    for (std::size_t i = 0; i < n; ++i)
        for (int k = 0; k < 4; ++k) {
            const double d = std::abs(double(a.rgba()[i][k]) - double(b.rgba()[i][k]));
            if (!(d <= worst)) worst = std::isnan(d) ? std::numeric_limits<double>::infinity() : d;
        }
    return worst;
}

// Largest error against the exact (double) front-to-back composite of `layers`.
double errorAgainstExact(const Image& result, const std::vector<Image>& layers) {
    double worst = 0.0;
    const std::size_t n = static_cast<std::size_t>(result.width()) * result.height();
    for (std::size_t i = 0; i < n; ++i) {
        double acc[4] = {0, 0, 0, 0};
        for (const Image& layer : layers) {
            const glm::vec4 p = layer.rgba()[i];
            const double t = 1.0 - acc[3];
            for (int k = 0; k < 4; ++k) acc[k] += t * p[k];
        }
        for (int k = 0; k < 4; ++k) {
            const double d = std::abs(acc[k] - double(result.rgba()[i][k]));
            if (!(d <= worst)) worst = std::isnan(d) ? std::numeric_limits<double>::infinity() : d;
        }
    }
    return worst;
}

// Number of pixels whose depth differs (depth is a min: exact).
long long depthMismatches(const Image& a, const Image& b) {
    if (a.hasDepth() != b.hasDepth()) return -1;
    if (!a.hasDepth()) return 0;
    long long bad = 0;
    const std::size_t n = static_cast<std::size_t>(a.width()) * a.height();
    for (std::size_t i = 0; i < n; ++i) bad += a.depth()[i] != b.depth()[i];
    return bad;
}

std::string describe(const Case& c, int size) {
    char text[160];
    std::snprintf(text, sizeof text, "%dx%d depth=%d folds=%s actives=%d seed=%u ranks=%d", c.width,
                  c.height, c.withDepth, c.explicitFolds ? "given" : "default",
                  static_cast<int>(c.actives), c.seed, size);
    return text;
}

std::string describe(const Case& c, int size, Transport t) {
    return describe(c, size) + " transport=" + transportName(t);
}

TEST(CompositeSerial, MatchesExactOverAndNearestDepth) {
    // Local to each rank: four layers, composited by the reference.
    const Case c{29, 17, true, false, Actives::Mixed, 1000u + static_cast<unsigned>(worldRank())};
    std::vector<Image> layers;
    for (int r = 0; r < 4; ++r) layers.push_back(cleanLayer(c, r));
    const Image result = compositeSerial(layers);
    ASSERT_EQ(result.width(), c.width);
    ASSERT_TRUE(result.hasDepth());
    EXPECT_LE(errorAgainstExact(result, layers), 6.0 * kUnitRoundoff * 3);
    long long bad = 0;
    for (int y = 0; y < c.height; ++y)
        for (int x = 0; x < c.width; ++x) {
            float z = kNoDepth;
            for (const Image& layer : layers) z = std::min(z, layer.depthAt(x, y));
            bad += result.depthAt(x, y) != z;
        }
    EXPECT_EQ(bad, 0);
    EXPECT_EQ(compositeSerial(std::vector<Image>{}).width(), 0);
}

TEST(BinarySwap, MatchesSerialReference) {
    const Communicator comm(MPI_COMM_WORLD);
    const double bound = 6.0 * kUnitRoundoff * std::max(1, comm.size() - 1);
    double worstPair = 0.0;
    for (const Transport t : kTransports)
        for (const Case& c : allCases()) {
            const Outcome out = runCase(c, comm, t);
            if (comm.rank() != 0) continue;
            std::vector<Image> layers;
            for (int r : makeOrder(c, comm.size())) layers.push_back(cleanLayer(c, r));
            const Image reference = compositeSerial(layers);
            const double pairError = maxError(out.gathered, reference);
            worstPair = std::max(worstPair, pairError);
            const std::string what = describe(c, comm.size(), t);
            EXPECT_LE(pairError, kIssueTolerance) << what;
            EXPECT_LE(errorAgainstExact(out.gathered, layers), bound) << what;
            EXPECT_LE(errorAgainstExact(reference, layers), bound) << what;
            EXPECT_EQ(out.gathered.hasDepth(), c.withDepth);
            EXPECT_EQ(depthMismatches(out.gathered, reference), 0) << what;
        }
    if (comm.rank() == 0)
        std::printf(
            "binary swap vs serial at %d ranks: max |difference| %.3g (bound vs exact "
            "%.3g)\n",
            comm.size(), worstPair, bound);
}

TEST(BinarySwap, PiecesPartitionTheFrame) {
    const Communicator comm(MPI_COMM_WORLD);
    const Machines machines(comm);
    const int pow2 = largestPowerOfTwo(comm.size());
    for (const Transport t : kTransports)
        for (const Case& c : allCases()) {
            const Outcome out = runCase(c, comm, t);
            std::vector<Rect> regions(comm.size());
            comm.allGather(&out.result.region, sizeof(Rect), regions.data());
            // Folded-away ranks: the back member of each pair.
            const std::vector<int> order = makeOrder(c, comm.size());
            std::vector<int> position(comm.size());
            for (int i = 0; i < comm.size(); ++i) position[order[i]] = i;
            std::vector<std::pair<int, int>> pairs = makeFolds(c, order);
            if (!c.explicitFolds)
                for (int f = 0; f < comm.size() - pow2; ++f)
                    pairs[f] = {order[2 * f], order[2 * f + 1]};
            std::vector<bool> folded(comm.size(), false), inPair(comm.size(), false);
            for (const auto& [a, b] : pairs) {
                folded[position[a] > position[b] ? a : b] = true;
                inPair[a] = inPair[b] = true;
            }
            const std::string what = describe(c, comm.size(), t);
            long long area = 0;
            for (int r = 0; r < comm.size(); ++r) {
                const Rect& a = regions[r];
                area += a.area();
                if (folded[r]) {
                    EXPECT_TRUE(a.empty()) << "rank " << r << " " << what;
                }
                EXPECT_TRUE(a.empty() || a.intersect({0, 0, c.width, c.height}) == a);
                for (int q = r + 1; q < comm.size(); ++q)
                    EXPECT_TRUE(a.intersect(regions[q]).empty())
                        << "ranks " << r << ", " << q << " " << what;
            }
            EXPECT_EQ(area, static_cast<long long>(c.width) * c.height) << what;
            // Log2 P rounds, after the fold for the ranks in a pair.
            int rounds = 0;
            while ((1 << rounds) < pow2) ++rounds;
            const int me = comm.rank();
            const int expected = folded[me] ? 1 : rounds + (inPair[me] ? 1 : 0);
            EXPECT_EQ(out.stats.rounds, expected) << what;
            // In place exactly where every member shares the (pretend) node.
            if (t == Transport::Messages) {
                EXPECT_EQ(out.stats.roundsInPlace, 0) << what;
            }
            // The whole machine is one node. Across machines (scripts/netcluster.sh) a round
            // with a member elsewhere goes by messages, and a piece is delivered into rank 0's
            // frame only from its machine (when the last round stayed there).
            if (t == Transport::Shared && machines.one()) {
                EXPECT_EQ(out.stats.roundsInPlace, out.stats.rounds) << what;
                EXPECT_EQ(out.result.delivered, me != 0 && !out.result.region.empty()) << what;
            }
            if (out.result.delivered) {
                EXPECT_TRUE(machines.same(me, 0)) << what;
            }
        }
}

TEST(BinarySwap, OnlyActivePixelsTravel) {
    const Communicator comm(MPI_COMM_WORLD);
    for (const Transport t : kTransports)
        for (const Case& c : allCases()) {
            const Outcome out = runCase(c, comm, t);
            const CompositeStats& st = out.stats;
            const std::string what = describe(c, comm.size(), t);
            // A rank's first round sends from its own active rectangle: nothing if it is empty.
            if (out.active.intersect({0, 0, c.width, c.height}).empty() && st.rounds > 0) {
                EXPECT_EQ(st.bytesSentPerRound[0], 0) << what;
            }
            EXPECT_EQ(static_cast<int>(st.bytesSentPerRound.size()), st.rounds);
            EXPECT_EQ(
                std::accumulate(st.bytesSentPerRound.begin(), st.bytesSentPerRound.end(), 0LL),
                st.bytesSent);
            if (c.actives == Actives::AllEmpty) {
                EXPECT_EQ(st.bytesSent, 0);
                EXPECT_EQ(st.bytesReceived, 0);
            }
            if (comm.size() == 1) {
                EXPECT_EQ(st.rounds, 0);
            }
            // What leaves some rank arrives at another.
            long long totals[2] = {st.bytesSent, st.bytesReceived}, sums[2] = {0, 0};
            MPI_Allreduce(totals, sums, 2, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
            EXPECT_EQ(sums[0], sums[1]) << what;
            // A full frame travels at most once per round from any one rank.
            const long long pixelBytes = 16 + (c.withDepth ? 4 : 0);
            EXPECT_LE(st.bytesSent,
                      static_cast<long long>(c.width) * c.height * pixelBytes * st.rounds);
        }
}

// The renderer's layout: the host (world rank 0) holds no piece, the render ranks (1..n−1)
// composite among themselves, and the pieces are gathered over the world onto the host. With
// a shared window over the world, the render ranks' last round writes into the host's frame.
TEST(GatherPieces, HostWithoutPieceAssemblesRenderRanks) {
    const int rank = worldRank(), size = worldSize();
    ASSERT_GE(size, 2) << "needs a host and a render rank (ctest runs it at 2 to 9 only)";
    MPI_Comm renderComm;
    MPI_Comm_split(MPI_COMM_WORLD, rank == 0 ? MPI_UNDEFINED : 0, rank, &renderComm);
    const Communicator world(MPI_COMM_WORLD);
    const Machines machines(world);  // one machine: every round in place (see above)
    for (const bool inPlace : {false, true})
        for (const Case& c : allCases()) {
            Layer layer = makeLayer(c, rank == 0 ? 0 : rank - 1);
            Frame frame = toFrame(layer.image, layer.active, PixelFormat::Rgba32f, c.withDepth);
            std::unique_ptr<SharedFrames> shared;
            if (inPlace) shared = std::make_unique<SharedFrames>(world, frame);
            CompositeResult piece;  // the host's: empty
            CompositeStats st;
            if (rank != 0) {
                const Communicator render(renderComm);
                CompositeOptions o;
                o.shared = shared.get();
                o.deliverTo = shared ? 0 : -1;  // a world rank: the host
                piece = composite(render, frame, makeOrder(c, render.size()), {}, o, &st);
            }
            gatherInPlace(world, 0, piece, frame, shared.get());
            world.barrier();
            shared.reset();
            const std::string what = describe(c, size - 1) + (inPlace ? " shared" : " messages");
            if (rank != 0) {
                if (inPlace && machines.one()) {
                    EXPECT_EQ(st.roundsInPlace, st.rounds) << what;
                    EXPECT_EQ(piece.delivered, !piece.region.empty() && size > 2) << what;
                }
                if (piece.delivered) {
                    EXPECT_TRUE(machines.same(rank, 0)) << what;
                }
                continue;
            }
            const Image gathered = toImage(frame);
            std::vector<Image> layers;
            for (int r : makeOrder(c, size - 1)) layers.push_back(cleanLayer(c, r));
            const Image reference = compositeSerial(layers);
            EXPECT_LE(maxError(gathered, reference), kIssueTolerance) << what;
            EXPECT_EQ(depthMismatches(gathered, reference), 0) << what;
        }
    if (renderComm != MPI_COMM_NULL) MPI_Comm_free(&renderComm);
}

// Where no region covers, the gathered frame is transparent (and the depth kNoDepth).
TEST(GatherPieces, UncoveredPixelsAreTransparent) {
    const Communicator comm(MPI_COMM_WORLD);
    const int w = 31, h = 13;
    // Rank r owns row r (rows past the rank count stay uncovered); values encode the rank.
    // Everything else of every frame is poison.
    Image image(w, h, true);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            image.at(x, y) = glm::vec4(std::numeric_limits<float>::quiet_NaN());
            image.depthAt(x, y) = -1.0f;
        }
    CompositeResult piece;
    if (comm.rank() < h) {
        piece.region = {0, comm.rank(), w, comm.rank() + 1};
        for (int x = 0; x < w; ++x) {
            image.at(x, comm.rank()) = glm::vec4(0.5f, 0.25f, float(x) / w, 1.0f);
            image.depthAt(x, comm.rank()) = float(comm.rank());
        }
    }
    Frame frame = toFrame(image, piece.region, PixelFormat::Rgba32f, true);
    const int root = comm.size() - 1;
    gatherInPlace(comm, root, piece, frame);
    if (comm.rank() != root) return;
    const Image out = toImage(frame);
    long long bad = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const bool covered = y < comm.size();
            const glm::vec4 want =
                covered ? glm::vec4(0.5f, 0.25f, float(x) / w, 1.0f) : glm::vec4(0.0f);
            const float wantZ = covered ? float(y) : kNoDepth;
            bad += out.at(x, y) != want || out.depthAt(x, y) != wantZ;
        }
    EXPECT_EQ(bad, 0);
}

}  // namespace
}  // namespace kdswap::comp
