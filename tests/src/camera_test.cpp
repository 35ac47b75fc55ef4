// The camera model against independent closed forms: azimuth is a right-handed rotation about
// the view-up vector as given (vtkCamera::Azimuth); resetCamera puts the bounding sphere
// (radius half the box diagonal) inside the view angle, distance r/sin(θ/2) (ParaView); a
// world point lands in the pixel a pinhole (or orthographic) projection written out here says,
// and the per-pixel ray through that pixel passes through the point; row 0 is the top.
#include "src/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <random>

#include "src/log.h"

namespace kdswap {
namespace {

constexpr double kPi = 3.14159265358979323846;

void expectNear(const glm::dvec3& got, const glm::dvec3& want, double eps, const char* what) {
    EXPECT_LE(glm::length(got - want), eps)
        << what << ": got (" << got.x << ", " << got.y << ", " << got.z << "), want (" << want.x
        << ", " << want.y << ", " << want.z << ")";
}

TEST(Camera, AzimuthIsARightHandedTurnAboutViewUp) {
    Camera c;
    c.focalPoint = {1.0, 2.0, 3.0};
    const double d = 5.0;
    c.position = c.focalPoint + glm::dvec3(0.0, 0.0, d);
    c.viewUp = {0.0, 1.0, 0.0};
    // +90° about +y takes +z to +x (right-hand rule), and on to −z, −x.
    expectNear(azimuth(c, 90.0).position, c.focalPoint + glm::dvec3(d, 0.0, 0.0), 1e-12, "90");
    expectNear(azimuth(c, 180.0).position, c.focalPoint + glm::dvec3(0.0, 0.0, -d), 1e-12, "180");
    expectNear(azimuth(c, -90.0).position, c.focalPoint + glm::dvec3(-d, 0.0, 0.0), 1e-12, "-90");
    expectNear(azimuth(c, 360.0).position, c.position, 1e-12, "360");
    // Only the position moves.
    const Camera turned = azimuth(c, 37.0);
    EXPECT_EQ(turned.focalPoint, c.focalPoint);
    EXPECT_EQ(turned.viewUp, c.viewUp);
    EXPECT_EQ(turned.viewAngle, c.viewAngle);
    // A scaled view-up is the same axis.
    Camera longUp = c;
    longUp.viewUp = {0.0, 7.0, 0.0};
    expectNear(azimuth(longUp, 90.0).position, c.focalPoint + glm::dvec3(d, 0.0, 0.0), 1e-12,
               "scaled up");
}

TEST(Camera, AzimuthUsesANonOrthogonalViewUpAsGiven) {
    Camera c;
    c.focalPoint = {-1.0, 0.5, 2.0};
    c.position = {3.0, -1.0, 6.0};
    c.viewUp = {0.3, 1.0, 0.4};  // not orthogonal to the view direction
    const glm::dvec3 axis = glm::normalize(c.viewUp);
    const glm::dvec3 v = c.position - c.focalPoint;
    ASSERT_GT(std::abs(glm::dot(axis, glm::normalize(v))), 0.1);
    for (double degrees : {30.0, 90.0, 145.0, -60.0}) {
        // glm's rotation matrix about the given axis (right-handed), an independent closed form.
        const glm::dmat4 r = glm::rotate(glm::dmat4(1.0), degrees * kPi / 180.0, axis);
        const glm::dvec3 want = c.focalPoint + glm::dvec3(r * glm::dvec4(v, 0.0));
        const glm::dvec3 got = azimuth(c, degrees).position;
        expectNear(got, want, 1e-12, "about the given view up");
        // The component along the axis and the distance stay (a rotation about that axis).
        EXPECT_NEAR(glm::dot(got - c.focalPoint, axis), glm::dot(v, axis), 1e-12);
        EXPECT_NEAR(glm::length(got - c.focalPoint), glm::length(v), 1e-12);
        // Rotating about the view up orthogonalised to the view would land elsewhere.
        const glm::dvec3 forward = glm::normalize(-v);
        const glm::dvec3 ortho = glm::normalize(c.viewUp - glm::dot(c.viewUp, forward) * forward);
        const glm::dmat4 ro = glm::rotate(glm::dmat4(1.0), degrees * kPi / 180.0, ortho);
        const glm::dvec3 other = c.focalPoint + glm::dvec3(ro * glm::dvec4(v, 0.0));
        EXPECT_GT(glm::length(got - other), 0.1) << degrees;
    }
}

TEST(Camera, ResetPutsTheBoundingSphereInsideTheViewAngle) {
    const Box3d box{{-1.0, -2.0, -3.0}, {3.0, 4.0, 5.0}};
    const glm::dvec3 centre(1.0, 1.0, 1.0);
    const double radius = 0.5 * std::sqrt(4.0 * 4.0 + 6.0 * 6.0 + 8.0 * 8.0);  // half diagonal
    for (double angle : {30.0, 60.0, 12.5}) {
        Camera in;
        in.viewAngle = angle;
        in.viewUp = {1.0, 0.0, 0.0};  // not given: reset to +y
        const Camera c = resetCamera(box, in, CameraOverrides{});
        const double distance = radius / std::sin(angle * kPi / 360.0);
        expectNear(c.focalPoint, centre, 1e-12, "focal point");
        expectNear(c.position, centre + glm::dvec3(0.0, 0.0, distance), 1e-9, "position");
        EXPECT_EQ(c.viewUp, glm::dvec3(0.0, 1.0, 0.0));
        EXPECT_NEAR(c.parallelScale, radius, 1e-12);
        // The sphere touches the view cone: the angle from the axis to its tangent is θ/2.
        EXPECT_NEAR(std::asin(radius / glm::length(c.position - c.focalPoint)), angle * kPi / 360.0,
                    1e-12);
    }
    // 60°: sin 30° = ½, the distance is the diameter.
    Camera sixty;
    sixty.viewAngle = 60.0;
    EXPECT_NEAR(resetCamera(box, sixty, {}).position.z, centre.z + 2.0 * radius, 1e-9);
}

TEST(Camera, ResetKeepsTheFieldsTheUserGave) {
    const Box3d box{{0.0, 0.0, 0.0}, {2.0, 2.0, 2.0}};
    Camera in;
    in.position = {9.0, 8.0, 7.0};
    in.focalPoint = {1.0, 1.5, 1.0};
    in.viewUp = {0.0, 0.0, 1.0};
    in.parallelScale = 0.25;
    CameraOverrides all;
    all.position = all.focalPoint = all.viewUp = all.parallelScale = true;
    const Camera kept = resetCamera(box, in, all);
    EXPECT_EQ(kept.position, in.position);
    EXPECT_EQ(kept.focalPoint, in.focalPoint);
    EXPECT_EQ(kept.viewUp, in.viewUp);
    EXPECT_EQ(kept.parallelScale, 0.25);
    // A given focal point without a position: the camera backs off from the given point.
    CameraOverrides focalOnly;
    focalOnly.focalPoint = true;
    const Camera c = resetCamera(box, in, focalOnly);
    const double distance = std::sqrt(12.0) / 2.0 / std::sin(15.0 * kPi / 180.0);
    expectNear(c.position, in.focalPoint + glm::dvec3(0.0, 0.0, distance), 1e-9, "backs off");
    // A point box still gets a camera (radius ½).
    const Camera point = resetCamera({{1.0, 1.0, 1.0}, {1.0, 1.0, 1.0}}, Camera{}, {});
    EXPECT_NEAR(point.parallelScale, 0.5, 1e-15);
}

// Where a world point lands, written out independently of camera.cpp: the view basis from
// the position, focal point and view up (right = forward × up, up' = right × forward), then
// the pinhole divide (perspective) or none (orthographic), then ndc → continuous pixel
// coordinates with pixel centres at integers: x right, y down from the top row.
struct HandProjection {
    glm::dvec2 pixel;  // (column, row) of the point, continuous
    double depth;      // along the view direction
};

HandProjection project(const Camera& c, int width, int height, const glm::dvec3& p) {
    const glm::dvec3 f = glm::normalize(c.focalPoint - c.position);
    const glm::dvec3 r = glm::normalize(glm::cross(f, c.viewUp));
    const glm::dvec3 u = glm::cross(r, f);
    const glm::dvec3 q = p - c.position;
    const double x = glm::dot(q, r), y = glm::dot(q, u), z = glm::dot(q, f);
    const double aspect = double(width) / height;
    double nx, ny;
    if (c.parallelProjection) {
        nx = x / (c.parallelScale * aspect);
        ny = y / c.parallelScale;
    } else {
        const double t = std::tan(c.viewAngle * kPi / 360.0);
        nx = x / (z * t * aspect);
        ny = y / (z * t);
    }
    return {{(nx + 1.0) * 0.5 * width - 0.5, (1.0 - ny) * 0.5 * height - 0.5}, z};
}

TEST(Camera, BoxCornersLandWhereTheHandProjectionSays) {
    const Box3d box{{-2.0, -1.0, -1.5}, {2.5, 1.5, 0.5}};
    const int width = 160, height = 96;
    for (bool ortho : {false, true}) {
        Camera c;
        c.position = {3.0, 2.5, 9.0};
        c.focalPoint = {0.2, -0.1, -0.4};
        c.viewUp = {0.1, 1.0, 0.2};  // oblique: the frame must orthogonalise it
        c.parallelProjection = ortho;
        c.parallelScale = 2.7;
        c.viewAngle = 38.0;
        const CameraFrame frame = cameraFrame(c, double(width) / height);
        for (int i = 0; i < 8; ++i) {
            const glm::dvec3 corner = box.corner(i);
            const HandProjection h = project(c, width, height, corner);
            ASSERT_GT(h.depth, 0.0);
            // The point the frame puts at that pixel position and depth is the corner.
            const glm::dvec2 ndc((h.pixel.x + 0.5) / width * 2.0 - 1.0,
                                 1.0 - (h.pixel.y + 0.5) / height * 2.0);
            expectNear(frame.pointAt(ndc, h.depth), corner, 1e-12, "pointAt inverts the hand");
            EXPECT_NEAR(frame.depthOf(corner), h.depth, 1e-12);
            // The ray through the centre of the pixel holding the corner passes within half a
            // pixel of it, and projects back onto that pixel's centre.
            const int px = static_cast<int>(std::floor(h.pixel.x + 0.5));
            const int py = static_cast<int>(std::floor(h.pixel.y + 0.5));
            const glm::dvec3 onRay = frame.pointAt(pixelNdc(px, py, width, height), h.depth);
            const HandProjection back = project(c, width, height, onRay);
            EXPECT_NEAR(back.pixel.x, px, 1e-9) << "corner " << i << (ortho ? " ortho" : "");
            EXPECT_NEAR(back.pixel.y, py, 1e-9) << "corner " << i << (ortho ? " ortho" : "");
            EXPECT_LE(std::abs(back.pixel.x - h.pixel.x), 0.5 + 1e-9);
            EXPECT_LE(std::abs(back.pixel.y - h.pixel.y), 0.5 + 1e-9);
        }
    }
}

TEST(Camera, PixelCentresAndRowOrientation) {
    // ndc of pixel centres: the first and last columns/rows sit half a pixel inside ±1.
    EXPECT_EQ(pixelNdc(0, 0, 4, 2), glm::dvec2(-0.75, 0.5));
    EXPECT_EQ(pixelNdc(3, 1, 4, 2), glm::dvec2(0.75, -0.5));
    // A point above the focal point (along view up) lands in a small row index, one to the
    // right (along forward × up) in a large column index.
    Camera c;
    c.position = {0.0, 0.0, 10.0};
    c.focalPoint = {0.0, 0.0, 0.0};
    c.viewUp = {0.0, 1.0, 0.0};
    const int width = 64, height = 48;
    const CameraFrame frame = cameraFrame(c, double(width) / height);
    EXPECT_EQ(frame.right, glm::dvec3(1.0, 0.0, 0.0));
    EXPECT_EQ(frame.up, glm::dvec3(0.0, 1.0, 0.0));
    const HandProjection above = project(c, width, height, {0.0, 1.0, 0.0});
    EXPECT_LT(above.pixel.y, height / 2.0 - 1.0);
    const HandProjection right = project(c, width, height, {1.0, 0.0, 0.0});
    EXPECT_GT(right.pixel.x, width / 2.0 + 1.0);
    // The top row's rays go up, the first column's go left.
    EXPECT_GT(frame.pointAt(pixelNdc(width / 2, 0, width, height), 10.0).y, 0.0);
    EXPECT_LT(frame.pointAt(pixelNdc(0, height / 2, width, height), 10.0).x, 0.0);
}

TEST(Camera, StepScaleIsTheRayLengthPerUnitDepth) {
    Camera c;
    c.position = {1.0, 2.0, 3.0};
    c.focalPoint = {-2.0, 0.0, -4.0};
    c.viewAngle = 50.0;
    const CameraFrame persp = cameraFrame(c, 1.5);
    c.parallelProjection = true;
    const CameraFrame ortho = cameraFrame(c, 1.5);
    const double t = std::tan(25.0 * kPi / 180.0);
    for (const glm::dvec2 ndc : {glm::dvec2(0.0), glm::dvec2(1.0, 1.0), glm::dvec2(-0.3, 0.8)}) {
        const double closed =
            std::sqrt(1.0 + std::pow(ndc.x * 1.5 * t, 2) + std::pow(ndc.y * t, 2));
        EXPECT_NEAR(persp.stepScale(ndc), closed, 1e-12);
        EXPECT_NEAR(glm::length(persp.pointAt(ndc, 2.0) - persp.eye) / 2.0, closed, 1e-12);
        EXPECT_EQ(ortho.stepScale(ndc), 1.0);
    }
}

TEST(Camera, ValidationNamesTheProblem) {
    auto message = [](const Camera& c) {
        try {
            validateCamera(c, "camera");
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    Camera ok;
    EXPECT_EQ(message(ok), "no error");
    Camera same = ok;
    same.position = same.focalPoint;
    EXPECT_NE(message(same).find("position equals the focal point"), std::string::npos);
    Camera zeroUp = ok;
    zeroUp.viewUp = glm::dvec3(0.0);
    EXPECT_NE(message(zeroUp).find("view_up is zero"), std::string::npos);
    Camera parallel = ok;
    parallel.viewUp = {0.0, 0.0, -2.0};
    EXPECT_NE(message(parallel).find("parallel to the view direction"), std::string::npos);
    Camera angle = ok;
    angle.viewAngle = 180.0;
    EXPECT_NE(message(angle).find("view_angle 180"), std::string::npos);
    Camera scale = ok;
    scale.parallelProjection = true;
    scale.parallelScale = 0.0;
    EXPECT_NE(message(scale).find("parallel_scale 0"), std::string::npos);
}

// The viewer's moves against closed forms: from (0, 0, 5) looking at the origin with view up +y,
// elevation +90° puts the camera above, at (0, 5, 0), with view up −z (the far side is up, as in
// VTK); dolly 2 halves the distance (or the parallel scale); a pan of half a view height moves
// both points by 0.5·tan(15°)·5 along +x for a 30° view angle.
TEST(Camera, ElevationDollyPanMatchClosedForms) {
    Camera c;
    c.position = {0, 0, 5};
    c.viewAngle = 30;
    const Camera up = elevation(c, 90);
    EXPECT_NEAR(glm::length(up.position - glm::dvec3(0, 5, 0)), 0.0, 1e-12);
    EXPECT_NEAR(glm::length(up.viewUp - glm::dvec3(0, 0, -1)), 0.0, 1e-12);
    const Camera down = elevation(c, -30);
    EXPECT_NEAR(down.position.y, -5 * std::sin(M_PI / 6), 1e-12);
    EXPECT_NEAR(glm::dot(down.viewUp, down.focalPoint - down.position), 0.0, 1e-12);
    EXPECT_NEAR(glm::length(dolly(c, 2).position - glm::dvec3(0, 0, 2.5)), 0.0, 1e-12);
    Camera ortho = c;
    ortho.parallelProjection = true;
    ortho.parallelScale = 3;
    EXPECT_DOUBLE_EQ(dolly(ortho, 2).parallelScale, 1.5);
    EXPECT_EQ(dolly(ortho, 2).position, ortho.position);
    const Camera moved = pan(c, 0.5, 0);
    const double shift = 0.5 * std::tan(M_PI / 12) * 5;
    EXPECT_NEAR(glm::length(moved.position - glm::dvec3(shift, 0, 5)), 0.0, 1e-12);
    EXPECT_NEAR(glm::length(moved.focalPoint - glm::dvec3(shift, 0, 0)), 0.0, 1e-12);
    EXPECT_NEAR(glm::length(pan(c, 0, 1).focalPoint - glm::dvec3(0, 2 * shift, 0)), 0.0, 1e-12);
}

}  // namespace
}  // namespace kdswap
