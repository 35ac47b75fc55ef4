// ParaView-style camera: reset, validation, frame and the per-pixel ray.
#include "src/camera.h"

#include <cmath>

#include "src/log.h"

namespace kdswap {
namespace {
constexpr double kPi = 3.14159265358979323846;
double radians(double degrees) { return degrees * kPi / 180.0; }
}  // namespace

Camera resetCamera(const Box3d& bounds, Camera camera, const CameraOverrides& given) {
    const glm::dvec3 center = bounds.center();
    // vtkRenderer::ResetCamera: the bounding sphere's radius is half the box diagonal, and the
    // distance puts that sphere inside the view angle.
    double radius = 0.5 * glm::length(bounds.extent());
    if (radius <= 0.0) radius = 0.5;
    if (!given.focalPoint) camera.focalPoint = center;
    if (!given.viewUp) camera.viewUp = {0.0, 1.0, 0.0};
    if (!given.position) {
        const double distance = radius / std::sin(radians(camera.viewAngle) * 0.5);
        camera.position = camera.focalPoint + glm::dvec3(0.0, 0.0, distance);
    }
    if (!given.parallelScale) camera.parallelScale = radius;
    return camera;
}

void validateCamera(const Camera& camera, const char* what) {
    const glm::dvec3 dir = camera.focalPoint - camera.position;
    if (glm::length(dir) <= 0.0)
        throw Error(
            fmt(what, ": camera position equals the focal point; expected distinct points"));
    if (glm::length(camera.viewUp) <= 0.0)
        throw Error(fmt(what, ": view_up is zero; expected a direction"));
    const double s = glm::length(glm::cross(glm::normalize(dir), glm::normalize(camera.viewUp)));
    if (s < 1e-6)
        throw Error(fmt(what,
                        ": view_up is parallel to the view direction; expected a direction "
                        "not parallel to focal_point − position"));
    if (camera.parallelProjection) {
        if (!(camera.parallelScale > 0.0) || !std::isfinite(camera.parallelScale))
            throw Error(fmt(what, ": parallel_scale ", camera.parallelScale,
                            ": expected a positive number"));
    } else if (!(camera.viewAngle > 0.0 && camera.viewAngle < 180.0)) {
        throw Error(fmt(what, ": view_angle ", camera.viewAngle, ": expected degrees in (0, 180)"));
    }
}

CameraFrame cameraFrame(const Camera& camera, double aspect) {
    CameraFrame f;
    f.eye = camera.position;
    f.forward = glm::normalize(camera.focalPoint - camera.position);
    f.right = glm::normalize(glm::cross(f.forward, camera.viewUp));
    f.up = glm::cross(f.right, f.forward);
    f.orthographic = camera.parallelProjection;
    f.halfHeight =
        f.orthographic ? camera.parallelScale : std::tan(radians(camera.viewAngle) * 0.5);
    f.halfWidth = f.halfHeight * aspect;
    return f;
}

glm::dvec3 CameraFrame::pointAt(glm::dvec2 ndc, double t) const {
    const glm::dvec3 lateral = ndc.x * halfWidth * right + ndc.y * halfHeight * up;
    if (orthographic) return eye + lateral + t * forward;
    return eye + t * (forward + lateral);
}

double CameraFrame::stepScale(glm::dvec2 ndc) const {
    if (orthographic) return 1.0;
    return glm::length(forward + ndc.x * halfWidth * right + ndc.y * halfHeight * up);
}

Camera azimuth(const Camera& camera, double degrees) {
    const double a = radians(degrees);
    // vtkCamera::Azimuth: about the view-up vector as given (not orthogonalised to the view).
    const glm::dvec3 axis = glm::normalize(camera.viewUp);
    const glm::dvec3 v = camera.position - camera.focalPoint;
    // Rodrigues: v' = v cos a + (k × v) sin a + k (k·v)(1 − cos a).
    const glm::dvec3 rotated = v * std::cos(a) + glm::cross(axis, v) * std::sin(a) +
                               axis * glm::dot(axis, v) * (1.0 - std::cos(a));
    Camera c = camera;
    c.position = camera.focalPoint + rotated;
    return c;
}

namespace {

// v rotated by angle a about unit axis k (Rodrigues): v cos a + (k × v) sin a + k (k·v)(1 − cos a).
glm::dvec3 rotated(const glm::dvec3& v, const glm::dvec3& k, double a) {
    return v * std::cos(a) + glm::cross(k, v) * std::sin(a) +
           k * glm::dot(k, v) * (1.0 - std::cos(a));
}

}  // namespace

Camera elevation(const Camera& camera, double degrees) {
    const glm::dvec3 v = camera.position - camera.focalPoint;
    const glm::dvec3 right = glm::normalize(glm::cross(-v, camera.viewUp));
    Camera c = camera;
    // About −right (vtkCamera::Elevation): a positive angle moves the camera up.
    c.position = camera.focalPoint + rotated(v, -right, radians(degrees));
    // View up orthogonal to the new direction: up = right × forward.
    c.viewUp = glm::normalize(glm::cross(right, camera.focalPoint - c.position));
    return c;
}

Camera dolly(const Camera& camera, double factor) {
    Camera c = camera;
    if (camera.parallelProjection)
        c.parallelScale = camera.parallelScale / factor;
    else
        c.position = camera.focalPoint + (camera.position - camera.focalPoint) / factor;
    return c;
}

Camera pan(const Camera& camera, double dx, double dy) {
    const CameraFrame f = cameraFrame(camera, 1.0);
    const double distance = glm::length(camera.focalPoint - camera.position);
    const double half = camera.parallelProjection ? f.halfHeight : f.halfHeight * distance;
    const glm::dvec3 shift = half * (dx * f.right + dy * f.up);
    Camera c = camera;
    c.position += shift;
    c.focalPoint += shift;
    return c;
}

}  // namespace kdswap
