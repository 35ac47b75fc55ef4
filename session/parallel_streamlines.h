// Streamlines traced in parallel over data, the design of VTK's vtkPStreamTracer and VisIt's
// integral curves: each rank holds one k-d brick of the field (with ghosts deep enough for one
// step's stages) and integrates the lines inside the region it owns; a line that leaves is handed,
// with its whole state, to the rank owning its next point. Rounds (integrate, exchange, count)
// go on until no line is left running: an all-reduced count, no polling. Every seed has exactly
// one owner (owned regions are half-open), so it gives one line, and a line handed on continues
// with the same bits as on one rank: the lines of any rank count equal the lines of one.
#pragma once

#include <optional>
#include <string>

#include "compositor/communicator.h"
#include "src/flow/polylines.h"
#include "src/flow/seeds.h"
#include "src/io/volume_io.h"

namespace kdswap::session {

struct StreamlineJob {
    std::string volume;  // a vector field (file or generator)
    std::optional<RawLayout> raw;
    SeedSpec seeds;
    TraceOptions trace;  // a step of 0: half a cell at the field's largest speed
    // A derived field sampled at every vertex (src/flow/derived_fields.h), or none.
    std::optional<DerivedField> scalar;
    // Pathlines: the field varies in time between the series' steps, `stepDuration` apart, from
    // `startTime`; otherwise the steady field of step `timeStep`.
    bool pathlines = false;
    double stepDuration = 1.0;
    double startTime = 0.0;
    int timeStep = 0;
    std::uint64_t random = 1;  // density seeds' hash seed: runs repeat
};

struct StreamlineStats {
    long long seeds = 0;       // seeds that started a line
    long long dropped = 0;     // seeds outside the domain
    long long steps = 0;       // accepted integration steps, all ranks
    long long handoffs = 0;    // lines handed from one rank to another
    long long notSampled = 0;  // lines ended where a step reached past the ghosts
    int rounds = 0;
    int ghost = 0;  // ghost voxels each brick held
    double readSeconds = 0.0;
    double traceSeconds = 0.0;      // the rounds, wall time
    double integrateSeconds = 0.0;  // all ranks' time integrating (the rest of the rounds is idle)
    int ranks = 1;
    double idleShare() const;
};

// Collective over `comm`. `root` receives the lines (in seed order) and the stats. Returns false
// on every rank when any rank failed (bad input: one line printed by `root`).
bool traceStreamlines(const comp::Communicator& comm, int root, const StreamlineJob& job,
                      Polylines* lines, StreamlineStats* stats);

}  // namespace kdswap::session
