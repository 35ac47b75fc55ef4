// Parallel streamlines (see parallel_streamlines.h): the brick and its ghosts, the seeds each
// rank owns, the rounds of integration and hand-off, the gather of the pieces.
#include "session/parallel_streamlines.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

#include "compositor/agreement.h"
#include "src/clock.h"
#include "src/kd_tree.h"
#include "src/log.h"
#include "src/wire.h"

namespace kdswap::session {
namespace {

// ---- bytes of lines and pieces (plain values, one machine's layout: one job's ranks) ----

std::vector<LineState> decodeLines(const std::vector<char>& bytes) {
    std::vector<LineState> lines;
    for (std::size_t at = 0; at < bytes.size();) lines.push_back(takePlain<LineState>(bytes, &at));
    return lines;
}

void encodePiece(std::vector<char>& out, const LinePiece& p) {
    appendPlain(out, p.key);
    appendPlain(out, p.piece);
    appendPlain(out, p.end);
    appendPlain(out, static_cast<std::uint64_t>(p.vertices.size()));
    appendPlain(out, p.vertices.data(), p.vertices.size());
}

void decodePieces(const std::vector<char>& bytes, std::vector<LinePiece>& pieces) {
    for (std::size_t at = 0; at < bytes.size();) {
        LinePiece p;
        p.key = takePlain<std::uint64_t>(bytes, &at);
        p.piece = takePlain<int>(bytes, &at);
        p.end = takePlain<LineEnd>(bytes, &at);
        p.vertices.resize(takePlain<std::uint64_t>(bytes, &at));
        takePlain(bytes, &at, p.vertices.data(), p.vertices.size());
        pieces.push_back(std::move(p));
    }
}

// ---- the brick ----

// What a rank holds: its field and vertex scalar, its tracer's inputs.
struct HeldField {
    VolumeInfo info;
    std::unique_ptr<FieldSampler> sampler;
    VertexScalar scalar;
    std::vector<float> weights;  // density seeding: the seeding field over the owned voxels
    int ghost = 0;
};

double largestSpeed(const VolumeRegion& r) {
    double largest = 0.0;
    for (std::size_t i = 0; i + 2 < r.values.size(); i += 3) {
        const double s = std::sqrt(double(r.values[i]) * r.values[i] +
                                   double(r.values[i + 1]) * r.values[i + 1] +
                                   double(r.values[i + 2]) * r.values[i + 2]);
        if (std::isfinite(s)) largest = std::max(largest, s);
    }
    return largest;
}

// Ghost voxels deep enough for a step's stages: the farthest a step can move (|h|·max|v|, over
// the smallest spacing), one voxel for the trilinear cell, one for a derived field's stencil,
// one of margin. A step that needs more is refused with one line.
int ghostFor(const StreamlineJob& job, double vmax, double spacing, TraceOptions* trace) {
    // No step given: half a cell at the largest speed.
    if (trace->step <= 0.0) trace->step = vmax > 0.0 ? 0.5 * spacing / vmax : 1.0;
    double reach = std::fabs(trace->step) * vmax;
    if (trace->integrator == Integrator::Rk45) {
        // Dormand–Prince's stages reach about its step (its c ≤ 1); the step is bounded to one
        // cell at the largest speed unless the user bounded it.
        if (trace->maxStep <= 0.0 && vmax > 0.0) trace->maxStep = spacing / vmax;
        reach = std::max(std::fabs(trace->step), trace->maxStep) * vmax;
    }
    const double voxels = reach / spacing;
    if (!(voxels <= 60.0))
        throw Error(fmt(job.volume, ": a step of ", std::max(trace->step, trace->maxStep),
                        " moves up to ", voxels, " voxels at the field's largest speed ", vmax,
                        ": expected at most 60 (give a smaller --step-time or --max-step-time)"));
    return static_cast<int>(std::ceil(voxels)) + 3;
}

HeldField holdBrick(const comp::Communicator& comm, const StreamlineJob& job, const KdTree& tree,
                    TraceOptions* trace) {
    HeldField held;
    std::unique_ptr<VolumeSource> source = openVolume(job.volume, job.raw ? &*job.raw : nullptr);
    held.info = source->info();
    const VolumeInfo& info = held.info;
    if (info.components != 3)
        throw Error(fmt(job.volume, ": holds scalars: expected a vector field (3 components)"));
    const int steps = info.steps;
    if (!job.pathlines && (job.timeStep < 0 || job.timeStep >= steps))
        throw Error(fmt(job.volume, ": --time ", job.timeStep, ": expected 0 to ", steps - 1));
    if (job.pathlines && steps < 2)
        throw Error(fmt(job.volume, ": --pathlines needs a time series: the field has one step"));
    std::vector<int> wanted;
    for (int s = job.pathlines ? 0 : job.timeStep; s < (job.pathlines ? steps : job.timeStep + 1);
         ++s)
        wanted.push_back(s);
    // The largest speed over the grid decides the ghosts (all ranks agree on it).
    const Box3i owned = tree.leafBox(comm.rank());
    double vmax = 0.0;
    for (int s : wanted) vmax = std::max(vmax, largestSpeed(source->readStep(owned, s)));
    comm.allMax(&vmax, 1);
    const double spacing = std::min({info.spacing.x, info.spacing.y, info.spacing.z});
    held.ghost = ghostFor(job, vmax, spacing, trace);
    const Box3i box = tree.brick(comm.rank(), held.ghost).ghosted;
    std::vector<VolumeRegion> regions;
    for (int s : wanted) regions.push_back(source->readStep(box, s));
    if (job.scalar) {
        // The derived field where its stencil is held: the box less a voxel inside the grid.
        Box3i inner = box;
        for (int a = 0; a < 3; ++a) {
            if (inner.lo[a] > 0) ++inner.lo[a];
            if (inner.hi[a] < info.dims[a]) --inner.hi[a];
        }
        held.scalar.box = inner;
        held.scalar.values = deriveField(*job.scalar, regions.front(), inner, info);
    }
    if (job.seeds.kind == SeedSpec::Kind::Density)
        held.weights = deriveField(job.seeds.field, regions.front(), owned, info);
    held.sampler = std::make_unique<FieldSampler>(info, std::move(regions), job.stepDuration);
    return held;
}

// ---- the seeds ----

bool insideGrid(glm::dvec3 index, glm::ivec3 dims) {
    return glm::all(glm::greaterThanEqual(index, glm::dvec3(0.0))) &&
           glm::all(glm::lessThanEqual(index, glm::dvec3(dims - 1)));
}

// The seeds this rank owns, in index space; `dropped` counts (on rank 0) those outside the grid.
std::vector<Seed> ownedSeeds(const comp::Communicator& comm, const StreamlineJob& job,
                             const KdTree& tree, const HeldField& held, long long* dropped) {
    const FieldSampler& field = *held.sampler;
    const OwnedRegion region = ownedRegion(tree, comm.rank());
    std::vector<Seed> seeds;
    if (job.seeds.kind != SeedSpec::Kind::Density) {
        const std::vector<glm::dvec3> all = explicitSeeds(job.seeds, held.info.worldBox());
        for (std::size_t i = 0; i < all.size(); ++i) {
            const glm::dvec3 index = field.indexFromWorld(all[i]);
            if (!insideGrid(index, held.info.dims)) {
                if (comm.rank() == 0) ++*dropped;
                continue;
            }
            if (region.contains(index)) seeds.push_back({i, index});
        }
        return seeds;
    }
    // Density: |field| over the owned voxels, the grid's largest and its quantized total.
    const Box3i owned = tree.leafBox(comm.rank());
    double largest = 0.0;
    for (float w : held.weights)
        if (std::isfinite(w)) largest = std::max(largest, std::fabs(double(w)));
    comm.allMax(&largest, 1);
    std::vector<double> weights(held.weights.begin(), held.weights.end());
    long long total = 0;
    for (double w : weights) total += quantizedWeight(w, largest);
    comm.allSum(&total, 1);
    return densitySeeds(job.seeds.density, weights, owned, held.info.dims, largest, total,
                        job.random);
}

}  // namespace

double StreamlineStats::idleShare() const {
    const double available = traceSeconds * ranks;
    return available > 0.0 ? std::clamp(1.0 - integrateSeconds / available, 0.0, 1.0) : 0.0;
}

bool traceStreamlines(const comp::Communicator& comm, int root, const StreamlineJob& job,
                      Polylines* lines, StreamlineStats* stats) {
    // 1. The brick, its ghosts and the seeds it owns; every rank agrees they loaded.
    const auto readStarted = Clock::now();
    TraceOptions trace = job.trace;
    std::optional<KdTree> tree;
    HeldField held;
    std::vector<Seed> seeds;
    long long dropped = 0;
    std::string failure;
    try {
        const VolumeInfo header = openVolume(job.volume, job.raw ? &*job.raw : nullptr)->info();
        tree.emplace(header.dims, comm.size());
        held = holdBrick(comm, job, *tree, &trace);
        seeds = ownedSeeds(comm, job, *tree, held, &dropped);
    } catch (const Error& e) {
        failure = e.what();
    }
    if (!comp::agreeOnSuccess(comm, root, failure)) return false;
    const double readSeconds = secondsSince(readStarted);

    // 2. Rounds: integrate every line held until it ends or leaves, hand the leavers on, count.
    const auto traceStarted = Clock::now();
    StreamlineTracer tracer(*held.sampler, trace, ownedRegion(*tree, comm.rank()),
                            job.scalar ? &held.scalar : nullptr);
    std::vector<LinePiece> pieces;
    std::vector<LineState> running;
    long long started = 0, steps = 0, handoffs = 0, notSampled = 0;
    for (const Seed& seed : seeds) {
        LineState line;
        LinePiece piece;
        const glm::dvec3 world = held.sampler->worldFromIndex(seed.index);
        if (!tracer.start(seed.key, world, job.pathlines ? job.startTime : 0.0, &line, &piece)) {
            ++dropped;
            continue;
        }
        ++started;
        pieces.push_back(std::move(piece));
        running.push_back(line);
    }
    double integrateSeconds = 0.0;
    int rounds = 0;
    std::vector<LineState> arriving;
    for (;;) {
        ++rounds;
        const auto integrateStarted = Clock::now();
        std::vector<std::vector<char>> outgoing(static_cast<std::size_t>(comm.size()));
        // Seeds' first pieces are already made; arriving lines start a new piece each.
        for (LineState& line : arriving) {
            LinePiece piece;
            piece.key = line.key;
            piece.piece = line.piece++;
            pieces.push_back(std::move(piece));
            running.push_back(line);
        }
        std::vector<std::size_t> pieceOf(running.size());
        for (std::size_t i = 0; i < running.size(); ++i)
            pieceOf[i] = pieces.size() - running.size() + i;
        for (std::size_t i = 0; i < running.size(); ++i) {
            LineState& line = running[i];
            LinePiece& piece = pieces[pieceOf[i]];
            if (!tracer.advance(line, piece, &steps)) {
                notSampled += piece.end == LineEnd::NotSampled;
                continue;
            }
            const int next = ownerOf(*tree, held.sampler->indexFromWorld(line.at.x));
            KDSWAP_CHECK(next >= 0 && next != comm.rank());
            appendPlain(outgoing[static_cast<std::size_t>(next)], line);
            ++handoffs;
        }
        running.clear();
        integrateSeconds += secondsSince(integrateStarted);
        arriving.clear();
        for (const std::vector<char>& bytes : comm.exchangeBytes(outgoing))
            for (const LineState& line : decodeLines(bytes)) arriving.push_back(line);
        long long left = static_cast<long long>(arriving.size());
        comm.allSum(&left, 1);
        if (left == 0) break;
    }
    const double traceSeconds = secondsSince(traceStarted);

    // 3. The pieces to the root, joined into lines; the counts summed there.
    std::vector<char> bytes;
    for (const LinePiece& p : pieces) encodePiece(bytes, p);
    const std::vector<std::vector<char>> all = comm.gatherBytes(bytes, root);
    long long counts[5] = {started, dropped, steps, handoffs, notSampled};
    comm.sumTo(counts, 5, root);
    double seconds[1] = {integrateSeconds};
    comm.sumTo(seconds, 1, root);
    if (comm.rank() != root) return true;
    std::vector<LinePiece> gathered;
    for (const std::vector<char>& b : all) decodePieces(b, gathered);
    *lines = assembleLines(std::move(gathered));
    lines->scalarName = job.scalar ? derivedFieldName(*job.scalar) : "";
    stats->seeds = counts[0];
    stats->dropped = counts[1];
    stats->steps = counts[2];
    stats->handoffs = counts[3];
    stats->notSampled = counts[4];
    stats->rounds = rounds;
    stats->ghost = held.ghost;
    stats->readSeconds = readSeconds;
    stats->traceSeconds = traceSeconds;
    stats->integrateSeconds = seconds[0];
    stats->ranks = comm.size();
    return true;
}

}  // namespace kdswap::session
