// Vector fields with known answers, over [−1,1]³ like the scalar generators (src/io/volume_io.h):
// `kdswap generate rotation:N out.vti` samples them on an N³ grid, and the tests integrate the
// analytic functions themselves to measure the integrators' order apart from the sampling.
//
//   rotation      v = (−y, x, 0): streamlines are circles about z, a revolution in time 2π.
//   helix         v = (−y, x, 0.2): helices about z, rising 0.4π a revolution.
//   abc           Arnold–Beltrami–Childress flow at πp: A sin πz + C cos πy, B sin πx + A cos πz,
//                 C sin πy + B cos πx with A = √3, B = √2, C = 1 (chaotic streamlines).
//   taylor-green  sin πx cos πy cos πz, −cos πx sin πy cos πz, 0 (cells of vortices).
//   shear         v = (0, (x + 1)/2, 0): the speed grows linearly along x (seeding tests).
//   wake          an aircraft's wake-vortex pair: two counter-rotating Lamb–Oseen vortices along
//                 x at y = ±0.35, z = 0 (circulation ±1, v_θ = Γ/(2πr)·(1 − e^(−r²/rc²))), their
//                 cores widening downstream (rc = 0.06·√(2 + x)), with an axial jet of 0.3 in
//                 each core.
//   double-gyre   Shadden, Lekien and Marsden's time-varying double gyre on [0,2]×[0,1] (A = 0.1,
//                 ε = 0.25, ω = 2π/10), extruded in z; 11 steps, one a unit of time, over a period.
#pragma once

#include <glm/glm.hpp>
#include <memory>
#include <string>

namespace kdswap {

class VolumeSource;

glm::dvec3 rotationField(glm::dvec3 p);
glm::dvec3 helixField(glm::dvec3 p);
glm::dvec3 abcField(glm::dvec3 p);
glm::dvec3 taylorGreenField(glm::dvec3 p);
glm::dvec3 shearField(glm::dvec3 p);
glm::dvec3 wakeField(glm::dvec3 p);
glm::dvec3 doubleGyreField(glm::dvec3 p, double t);

namespace detail {
// The vector generators as sources ("rotation[:N]", ...); null when `spec` names none of them.
// Throws kdswap::Error on a malformed size.
std::unique_ptr<VolumeSource> openVectorGenerator(const std::string& spec);
}  // namespace detail

}  // namespace kdswap
