// The integrators and the tracer against fields with known answers: solid-body rotation (whose
// streamlines are circles, and whose linear field trilinear interpolation reproduces exactly),
// and ABC flow, where the measured order of convergence must be the method's: 4 for RK4 and 5
// for Dormand–Prince in the step on the analytic field, 2 in the grid spacing on sampled data
// (trilinear interpolation's).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "src/flow/streamline_tracer.h"
#include "src/flow/vector_fields.h"
#include "src/io/volume_io.h"

namespace kdswap {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The whole grid of a vector generator, held by one sampler.
FieldSampler sampled(const std::string& spec) {
    auto source = openVolume(spec, nullptr);
    std::vector<VolumeRegion> steps{source->read(source->info().indexBox())};
    return FieldSampler(source->info(), std::move(steps), 1.0);
}

OwnedRegion everywhere() {
    constexpr double inf = std::numeric_limits<double>::infinity();
    return {glm::dvec3(-inf), glm::dvec3(inf)};
}

std::vector<LineVertex> trace(const FieldSampler& field, const TraceOptions& options,
                              glm::dvec3 seed) {
    StreamlineTracer tracer(field, options, everywhere(), nullptr);
    LineState line;
    LinePiece piece;
    EXPECT_TRUE(tracer.start(0, seed, 0.0, &line, &piece));
    long long steps = 0;
    EXPECT_FALSE(tracer.advance(line, piece, &steps));
    return piece.vertices;
}

// The analytic ABC field as an integrator's field.
SampleStatus abc(glm::dvec3 x, double, glm::dvec3* v) {
    *v = abcField(x);
    return SampleStatus::Ok;
}

// Where RK4 (or Dormand–Prince at a fixed step) takes `seed` in time T at n steps.
glm::dvec3 integrate(Integrator method, glm::dvec3 seed, double time, int n) {
    const double h = time / n;
    FlowPoint p{seed, 0.0, abcField(seed)};
    for (int i = 0; i < n; ++i) {
        FlowPoint next;
        double error = 0.0;
        const SampleStatus s = method == Integrator::Rk4
                                   ? rk4Step(abc, p, h, &next)
                                   : dormandPrinceStep(abc, p, h, &next, &error);
        EXPECT_EQ(s, SampleStatus::Ok);
        p = next;
    }
    return p.x;
}

TEST(FlowIntegrators, Rk4OnSampledRotationClosesEachCircle) {
    // 64 steps a revolution: RK4's own error is 2π·h⁴/120 ≈ 4.9e-6 R (its phase error; the
    // radius drifts by h⁶/144 a step); the grid's float values add rounding only. A bound of
    // 6e-6 R catches a step twice as long (16× the error) and a field off by one part in 10⁵.
    const FieldSampler field = sampled("rotation:33");
    TraceOptions options;
    options.step = 2.0 * kPi / 64.0;
    options.maxSteps = 64;
    for (double r : {0.2, 0.5, 0.7, 0.9}) {
        const std::vector<LineVertex> line = trace(field, options, {r, 0.0, 0.1});
        ASSERT_EQ(line.size(), 65u);
        const double gap = glm::length(line.back().x - line.front().x);
        std::printf("radius %.1f: the circle closes within %.3g R\n", r, gap / r);
        EXPECT_LE(gap, 6e-6 * r) << "radius " << r;
        EXPECT_GT(gap, 1e-6 * r) << "the RK4 error is there to be measured";
        // The arc length is the polygon's: 64 chords of 2r·sin(π/64).
        EXPECT_NEAR(line.back().length, 128.0 * r * std::sin(kPi / 64.0), 1e-5 * r);
        EXPECT_NEAR(line.back().t, 2.0 * kPi, 1e-12);
        EXPECT_NEAR(line[10].speed, r, 1e-6);
    }
    options.step = 2.0 * kPi / 32.0;
    options.maxSteps = 32;
    const std::vector<LineVertex> coarse = trace(field, options, {0.5, 0.0, 0.1});
    EXPECT_GT(glm::length(coarse.back().x - coarse.front().x), 6e-6 * 0.5)
        << "the bound must fail a coarser step";
}

TEST(FlowIntegrators, Rk4IsFourthOrderInTheStepOnAnalyticAbcFlow) {
    const glm::dvec3 seeds[] = {{0.1, 0.2, 0.3}, {-0.4, 0.25, 0.1}, {0.3, -0.6, -0.2}};
    for (const glm::dvec3& seed : seeds) {
        const glm::dvec3 exact = integrate(Integrator::Rk45, seed, 0.5, 4096);
        const double e1 = glm::length(integrate(Integrator::Rk4, seed, 0.5, 16) - exact);
        const double e2 = glm::length(integrate(Integrator::Rk4, seed, 0.5, 32) - exact);
        std::printf("RK4 order in the step: %.3f\n", std::log2(e1 / e2));
        EXPECT_NEAR(std::log2(e1 / e2), 4.0, 0.3) << e1 << " " << e2;
    }
}

TEST(FlowIntegrators, DormandPrinceIsFifthOrderInTheStep) {
    const glm::dvec3 seed{0.1, 0.2, 0.3};
    const glm::dvec3 exact = integrate(Integrator::Rk45, seed, 0.5, 4096);
    const double e1 = glm::length(integrate(Integrator::Rk45, seed, 0.5, 16) - exact);
    const double e2 = glm::length(integrate(Integrator::Rk45, seed, 0.5, 32) - exact);
    std::printf("Dormand-Prince order in the step: %.3f\n", std::log2(e1 / e2));
    EXPECT_NEAR(std::log2(e1 / e2), 5.0, 0.3) << e1 << " " << e2;
}

TEST(FlowIntegrators, SampledAbcConvergesAtSecondOrderInTheGrid) {
    // Trilinear interpolation's error is O(Δx²): on 64³ and 128³ the lines' distance from the
    // analytic field's lines (same step, so the integrator's error cancels) falls by the square
    // of the spacings' ratio 127/63.
    const FieldSampler coarse = sampled("abc:64"), fine = sampled("abc:128");
    TraceOptions options;
    options.step = 1.0 / 512.0;
    options.maxSteps = 64;
    double e64 = 0.0, e128 = 0.0;
    for (int i = 0; i < 16; ++i) {
        const glm::dvec3 seed(-0.3 + 0.04 * i, 0.2 - 0.03 * i, -0.1 + 0.02 * i);
        const glm::dvec3 exact = integrate(Integrator::Rk4, seed, 0.125, 64);
        const std::vector<LineVertex> a = trace(coarse, options, seed),
                                      b = trace(fine, options, seed);
        ASSERT_EQ(a.size(), 65u) << "inside the grid all the way";
        ASSERT_EQ(b.size(), 65u);
        e64 += glm::length(a.back().x - exact);
        e128 += glm::length(b.back().x - exact);
    }
    const double order = std::log(e64 / e128) / std::log(127.0 / 63.0);
    std::printf("order in the grid spacing (64^3 to 128^3): %.3f\n", order);
    EXPECT_NEAR(order, 2.0, 0.2) << e64 << " " << e128;
}

TEST(FlowIntegrators, Rk45KeepsToTheCircleWithinItsTolerance) {
    const FieldSampler field = sampled("rotation:33");
    TraceOptions options;
    options.integrator = Integrator::Rk45;
    options.step = 0.01;
    options.maxSteps = 100000;
    options.maxLength = 2.0 * kPi * 0.6;
    for (double tolerance : {1e-5, 1e-8}) {
        options.tolerance = tolerance;
        const std::vector<LineVertex> line = trace(field, options, {0.6, 0.0, 0.0});
        double drift = 0.0;
        for (const LineVertex& v : line)
            drift = std::max(drift, std::fabs(std::hypot(v.x.x, v.x.y) - 0.6));
        // Each accepted step errs by at most the tolerance; they add up over the steps.
        EXPECT_LE(drift, tolerance * static_cast<double>(line.size())) << tolerance;
        EXPECT_LT(line.size(), 400u) << "adaptive steps, not the first step's 0.01";
    }
}

TEST(FlowIntegrators, PathlinesFollowAFieldThatChangesBetweenSteps) {
    // Step s of the series is the rotation at angular speed 1 + s, the steps 0.5 apart: linear
    // in time between them, as the sampler interpolates, so v = (1 + 2t)·(−y, x) exactly and the
    // pathline from (r, 0) turns by θ(t) = t + t². RK4 at h = 0.01 errs by ~1e-9 over it.
    auto source = openVolume("rotation:17", nullptr);
    const VolumeInfo& info = source->info();
    std::vector<VolumeRegion> steps;
    for (int s = 0; s < 5; ++s) {
        VolumeRegion r = source->read(info.indexBox());
        for (float& v : r.values) v *= static_cast<float>(1 + s);
        steps.push_back(std::move(r));
    }
    const FieldSampler field(info, std::move(steps), 0.5);
    EXPECT_DOUBLE_EQ(field.duration(), 2.0);
    TraceOptions options;
    options.step = 0.01;
    options.maxSteps = 200;
    const std::vector<LineVertex> line = trace(field, options, {0.5, 0.0, 0.0});
    ASSERT_EQ(line.size(), 201u);
    EXPECT_NEAR(line.back().t, 2.0, 1e-12);
    const glm::dvec3 exact(0.5 * std::cos(6.0), 0.5 * std::sin(6.0), 0.0);
    EXPECT_LT(glm::length(line.back().x - exact), 1e-6);
    EXPECT_NEAR(line.back().speed, 0.5 * 5.0, 1e-5) << "v = (1 + 2t)·r at t = 2";
    // Past the series' last step the line ends.
    options.maxSteps = 1000;
    StreamlineTracer tracer(field, options, everywhere(), nullptr);
    LineState state;
    LinePiece piece;
    ASSERT_TRUE(tracer.start(0, {0.5, 0.0, 0.0}, 0.0, &state, &piece));
    long long n = 0;
    EXPECT_FALSE(tracer.advance(state, piece, &n));
    EXPECT_EQ(piece.end, LineEnd::DomainEdge);
    EXPECT_NEAR(piece.vertices.back().t, 2.0, 1e-9);
    EXPECT_EQ(n, 200);
}

TEST(FlowIntegrators, LinesEndAtTheGridsEdgeAndAtLowSpeed) {
    const FieldSampler field = sampled("shear:17");  // v = (0, (x + 1)/2, 0)
    TraceOptions options;
    options.step = 0.05;
    options.maxSteps = 10000;
    const std::vector<LineVertex> line = trace(field, options, {0.0, 0.0, 0.0});
    // Up the y axis at speed 0.5 until the next step would leave y ≤ 1.
    EXPECT_GE(line.back().x.y, 1.0 - 0.5 * 0.05 - 1e-12);
    EXPECT_LE(line.back().x.y, 1.0);
    StreamlineTracer tracer(field, options, everywhere(), nullptr);
    LineState state;
    LinePiece piece;
    ASSERT_TRUE(tracer.start(0, {-1.0, 0.0, 0.0}, 0.0, &state, &piece));  // speed 0 at x = −1
    long long steps = 0;
    EXPECT_FALSE(tracer.advance(state, piece, &steps));
    EXPECT_EQ(piece.end, LineEnd::LowSpeed);
    EXPECT_FALSE(tracer.start(0, {0.0, 1.5, 0.0}, 0.0, &state, &piece)) << "outside the grid";
}

}  // namespace
}  // namespace kdswap
