// One step of a streamline's integration dx/dt = v(x, t): classical Runge–Kutta of order 4 with a
// fixed step, and Dormand–Prince 5(4) with error control (the embedded pair of Dormand and Prince
// 1980, first same as last: the last stage is the next step's first). `Field` is any callable
// `SampleStatus(glm::dvec3 x, double t, glm::dvec3* v)`; a stage that cannot be sampled ends the
// step with its status and leaves the state as it was. Both directions: h < 0 goes back in time.
#pragma once

#include <algorithm>
#include <cmath>
#include <glm/glm.hpp>

#include "src/flow/field_sampler.h"

namespace kdswap {

enum class Integrator { Rk4, Rk45 };

// Where a line is: the point, the time, and the velocity there (k1 of the next step).
struct FlowPoint {
    glm::dvec3 x{0.0};
    double t = 0.0;
    glm::dvec3 v{0.0};
};

// x(t + h) = x + h/6·(k1 + 2k2 + 2k3 + k4), k1 = v(x, t) = from.v.
template <class Field>
SampleStatus rk4Step(const Field& field, const FlowPoint& from, double h, FlowPoint* to) {
    const glm::dvec3 k1 = from.v;
    glm::dvec3 k2, k3, k4, v;
    SampleStatus s;
    if ((s = field(from.x + 0.5 * h * k1, from.t + 0.5 * h, &k2)) != SampleStatus::Ok) return s;
    if ((s = field(from.x + 0.5 * h * k2, from.t + 0.5 * h, &k3)) != SampleStatus::Ok) return s;
    if ((s = field(from.x + h * k3, from.t + h, &k4)) != SampleStatus::Ok) return s;
    const glm::dvec3 x = from.x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    if ((s = field(x, from.t + h, &v)) != SampleStatus::Ok) return s;
    *to = {x, from.t + h, v};
    return SampleStatus::Ok;
}

// One Dormand–Prince attempt of step h from `from`: the fifth-order point (its velocity the
// seventh stage) and the distance to the embedded fourth-order point, the local error estimate.
template <class Field>
SampleStatus dormandPrinceStep(const Field& field, const FlowPoint& from, double h, FlowPoint* to,
                               double* error) {
    // Butcher tableau (Dormand & Prince 1980, Table 2).
    static constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
    static constexpr double a21 = 1.0 / 5;
    static constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
    static constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
    static constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                            a54 = -212.0 / 729;
    static constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247,
                            a64 = 49.0 / 176, a65 = -5103.0 / 18656;
    static constexpr double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192,
                            b5 = -2187.0 / 6784, b6 = 11.0 / 84;
    // b − b*: the fifth-order weights less the embedded fourth-order ones.
    static constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920,
                            e5 = -17253.0 / 339200, e6 = 22.0 / 525, e7 = -1.0 / 40;
    const glm::dvec3& x = from.x;
    const double t = from.t;
    const glm::dvec3 k1 = from.v;
    glm::dvec3 k2, k3, k4, k5, k6, k7;
    SampleStatus s;
    if ((s = field(x + h * a21 * k1, t + c2 * h, &k2)) != SampleStatus::Ok) return s;
    if ((s = field(x + h * (a31 * k1 + a32 * k2), t + c3 * h, &k3)) != SampleStatus::Ok) return s;
    if ((s = field(x + h * (a41 * k1 + a42 * k2 + a43 * k3), t + c4 * h, &k4)) != SampleStatus::Ok)
        return s;
    if ((s = field(x + h * (a51 * k1 + a52 * k2 + a53 * k3 + a54 * k4), t + c5 * h, &k5)) !=
        SampleStatus::Ok)
        return s;
    if ((s = field(x + h * (a61 * k1 + a62 * k2 + a63 * k3 + a64 * k4 + a65 * k5), t + h, &k6)) !=
        SampleStatus::Ok)
        return s;
    const glm::dvec3 x5 = x + h * (b1 * k1 + b3 * k3 + b4 * k4 + b5 * k5 + b6 * k6);
    if ((s = field(x5, t + h, &k7)) != SampleStatus::Ok) return s;
    *error = glm::length(h * (e1 * k1 + e3 * k3 + e4 * k4 + e5 * k5 + e6 * k6 + e7 * k7));
    *to = {x5, t + h, k7};
    return SampleStatus::Ok;
}

// The next step's size after an attempt with local error `error` against `tolerance`:
// h·0.9·(tolerance/error)^(1/5), by at most 5× up and 5× down.
inline double nextStepSize(double h, double error, double tolerance) {
    const double factor = error > 0.0 ? 0.9 * std::pow(tolerance / error, 0.2) : 5.0;
    return h * std::clamp(factor, 0.2, 5.0);
}

}  // namespace kdswap
