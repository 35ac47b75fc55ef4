// A streamline traced inside the region one rank owns: from a seed, step by step, until it ends
// (its step count, its length, a low speed, the domain's edge) or leaves the region, when its
// state is handed to the rank that owns the next point (session/parallel_streamlines.h). The
// state is everything the next step depends on, so a line handed on continues exactly as it
// would have on one rank.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "src/flow/field_sampler.h"
#include "src/flow/integrators.h"
#include "src/kd_tree.h"

namespace kdswap {

struct TraceOptions {
    Integrator integrator = Integrator::Rk4;
    double step = 0.0;        // rk4: the step; rk45: the first (time units; > 0)
    double tolerance = 1e-6;  // rk45: the local error allowed a step (world length)
    double minStep = 0.0;     // rk45: smallest |h| (0: step·1e-6)
    double maxStep = 0.0;     // rk45: largest |h| (0: no bound)
    int maxSteps = 1000;
    double maxLength = std::numeric_limits<double>::infinity();
    double minSpeed = 1e-9;  // a line ends where |v| falls below this
    bool backward = false;   // integrate against the flow (and back in time)
};

// Why a line ended (the .vtp's "Termination" cell data).
enum class LineEnd : std::int32_t {
    Running = -1,
    MaxSteps = 0,
    MaxLength = 1,
    LowSpeed = 2,
    DomainEdge = 3,    // the next step would leave the grid (or the series' time)
    StepTooSmall = 4,  // rk45 could not meet the tolerance at the smallest step
    NotSampled = 5,    // a step reached past the ghosts of the rank that owned its start
};
const char* lineEndName(LineEnd end);

struct LineState {
    std::uint64_t key = 0;  // the seed's place in the output order
    FlowPoint at;           // where the line is, and the velocity there
    double length = 0.0;    // arc length so far
    int steps = 0;
    double h = 0.0;  // the next step (signed: negative backward)
    int piece = 0;   // pieces already written (the next one's index)
};

struct LineVertex {
    glm::dvec3 x{0.0};
    double t = 0.0;
    double length = 0.0;
    float speed = 0.0f;
    float scalar = 0.0f;  // the chosen scalar at x (NaN where not held)
};

// The vertices one rank computed of one line, in order; pieces of a line abut without a gap or
// a repeated vertex.
struct LinePiece {
    std::uint64_t key = 0;
    int piece = 0;
    std::vector<LineVertex> vertices;
    LineEnd end = LineEnd::Running;
};

// The continuous index-space region leaf `leaf` owns: [lo − ½, hi − ½) along each axis of its
// voxel range, open to infinity on the grid's faces, so every point has one owner.
struct OwnedRegion {
    glm::dvec3 lo{0.0};
    glm::dvec3 hi{0.0};
    bool contains(glm::dvec3 index) const {
        return glm::all(glm::greaterThanEqual(index, lo)) && glm::all(glm::lessThan(index, hi));
    }
};
OwnedRegion ownedRegion(const KdTree& tree, int leaf);
// The leaf owning `index` (-1 for NaN).
int ownerOf(const KdTree& tree, glm::dvec3 index);

// A scalar sampled at each vertex: values over `box` (x fastest).
struct VertexScalar {
    std::vector<float> values;
    Box3i box;
};

class StreamlineTracer {
  public:
    // `scalar` may be null (vertices then carry NaN).
    StreamlineTracer(const FieldSampler& field, const TraceOptions& options, OwnedRegion owned,
                     const VertexScalar* scalar);

    // Starts the line of a seed this rank owns: its first vertex. False (and nothing written)
    // when the seed lies outside the domain or where the field cannot be sampled.
    bool start(std::uint64_t key, glm::dvec3 seed, double t0, LineState* line, LinePiece* piece);
    // Steps until the line ends (piece->end set; false) or leaves the owned region (true: `line`
    // holds what the next rank needs). Adds the steps taken to *steps.
    bool advance(LineState& line, LinePiece& piece, long long* steps);

  private:
    LineVertex vertex(const FlowPoint& p, double length) const;
    // One accepted step from line.at, or why none could be taken.
    LineEnd step(LineState& line, FlowPoint* next) const;

    const FieldSampler& field_;
    TraceOptions options_;
    OwnedRegion owned_;
    const VertexScalar* scalar_;
};

}  // namespace kdswap
