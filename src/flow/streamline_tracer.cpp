// Tracing a line inside one rank's region (see streamline_tracer.h).
#include "src/flow/streamline_tracer.h"

#include <cmath>

#include "src/log.h"

namespace kdswap {

const char* lineEndName(LineEnd end) {
    switch (end) {
        case LineEnd::Running:
            return "running";
        case LineEnd::MaxSteps:
            return "max-steps";
        case LineEnd::MaxLength:
            return "max-length";
        case LineEnd::LowSpeed:
            return "low-speed";
        case LineEnd::DomainEdge:
            return "domain-edge";
        case LineEnd::StepTooSmall:
            return "step-too-small";
        case LineEnd::NotSampled:
            return "not-sampled";
    }
    return "?";
}

OwnedRegion ownedRegion(const KdTree& tree, int leaf) {
    const Box3i& box = tree.leafBox(leaf);
    constexpr double inf = std::numeric_limits<double>::infinity();
    OwnedRegion r;
    for (int a = 0; a < 3; ++a) {
        r.lo[a] = box.lo[a] == 0 ? -inf : box.lo[a] - 0.5;
        r.hi[a] = box.hi[a] == tree.dims()[a] ? inf : box.hi[a] - 0.5;
    }
    return r;
}

int ownerOf(const KdTree& tree, glm::dvec3 index) {
    for (int leaf = 0; leaf < tree.leafCount(); ++leaf)
        if (ownedRegion(tree, leaf).contains(index)) return leaf;
    return -1;
}

StreamlineTracer::StreamlineTracer(const FieldSampler& field, const TraceOptions& options,
                                   OwnedRegion owned, const VertexScalar* scalar)
    : field_(field), options_(options), owned_(owned), scalar_(scalar) {
    KDSWAP_CHECK(options_.step > 0.0);
    if (options_.minStep <= 0.0) options_.minStep = options_.step * 1e-6;
    if (options_.maxStep <= 0.0) options_.maxStep = std::numeric_limits<double>::infinity();
}

LineVertex StreamlineTracer::vertex(const FlowPoint& p, double length) const {
    LineVertex v;
    v.x = p.x;
    v.t = p.t;
    v.length = length;
    v.speed = static_cast<float>(glm::length(p.v));
    double s = std::numeric_limits<double>::quiet_NaN();
    if (scalar_) field_.scalar(scalar_->values, scalar_->box, p.x, &s);
    v.scalar = static_cast<float>(s);
    return v;
}

bool StreamlineTracer::start(std::uint64_t key, glm::dvec3 seed, double t0, LineState* line,
                             LinePiece* piece) {
    FlowPoint p{seed, t0, glm::dvec3(0.0)};
    if (field_.velocity(seed, t0, &p.v) != SampleStatus::Ok) return false;
    *line = LineState{};
    line->key = key;
    line->at = p;
    line->h = options_.backward ? -options_.step : options_.step;
    *piece = LinePiece{};
    piece->key = key;
    piece->vertices.push_back(vertex(p, 0.0));
    line->piece = 1;
    return true;
}

LineEnd StreamlineTracer::step(LineState& line, FlowPoint* next) const {
    const auto sample = [this](glm::dvec3 x, double t, glm::dvec3* v) {
        return field_.velocity(x, t, v);
    };
    if (options_.integrator == Integrator::Rk4) {
        const SampleStatus s = rk4Step(sample, line.at, line.h, next);
        if (s == SampleStatus::OutsideDomain) return LineEnd::DomainEdge;
        if (s == SampleStatus::OutsideRegion) return LineEnd::NotSampled;
        return LineEnd::Running;
    }
    // Dormand–Prince: retry smaller until the error is within the tolerance; near the domain's
    // edge, halve the step to end close to it.
    const double sign = line.h < 0.0 ? -1.0 : 1.0;
    for (;;) {
        double error = 0.0;
        const SampleStatus s = dormandPrinceStep(sample, line.at, line.h, next, &error);
        if (s == SampleStatus::OutsideRegion) return LineEnd::NotSampled;
        if (s == SampleStatus::OutsideDomain) {
            if (std::fabs(line.h) * 0.5 < options_.minStep) return LineEnd::DomainEdge;
            line.h *= 0.5;
            continue;
        }
        const double h = nextStepSize(line.h, error, options_.tolerance);
        const double bounded = sign * std::min(std::fabs(h), options_.maxStep);
        if (error <= options_.tolerance) {
            line.h = bounded;
            return LineEnd::Running;
        }
        if (std::fabs(bounded) < options_.minStep) return LineEnd::StepTooSmall;
        line.h = bounded;
    }
}

bool StreamlineTracer::advance(LineState& line, LinePiece& piece, long long* steps) {
    piece.key = line.key;
    for (;;) {
        if (line.steps >= options_.maxSteps) {
            piece.end = LineEnd::MaxSteps;
            return false;
        }
        if (glm::length(line.at.v) < options_.minSpeed) {
            piece.end = LineEnd::LowSpeed;
            return false;
        }
        FlowPoint next;
        const LineEnd end = step(line, &next);
        if (end != LineEnd::Running) {
            piece.end = end;
            return false;
        }
        line.length += glm::length(next.x - line.at.x);
        line.at = next;
        ++line.steps;
        ++*steps;
        piece.vertices.push_back(vertex(next, line.length));
        if (line.length >= options_.maxLength) {
            piece.end = LineEnd::MaxLength;
            return false;
        }
        if (!owned_.contains(field_.indexFromWorld(next.x))) return true;
    }
}

}  // namespace kdswap
