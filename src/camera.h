// The camera, named as ParaView's: position, focal point, view up, and either a perspective
// view angle (vertical, degrees) or an orthographic parallel scale (half the view height in
// world units). Also the per-pixel ray that every rank and every reference computes the same
// way, so that sample positions agree bit for bit across ranks.
#pragma once

#include <glm/glm.hpp>

#include "src/box.h"

namespace kdswap {

struct Camera {
    glm::dvec3 position{0.0, 0.0, 1.0};
    glm::dvec3 focalPoint{0.0};
    glm::dvec3 viewUp{0.0, 1.0, 0.0};
    bool parallelProjection = false;
    double parallelScale = 1.0;
    double viewAngle = 30.0;
};

// Which camera fields the user set; the rest come from resetCamera.
struct CameraOverrides {
    bool position = false;
    bool focalPoint = false;
    bool viewUp = false;
    bool parallelScale = false;
};

// ParaView's reset camera: looks down −Z at the box centre from the distance where the
// bounding sphere fills the view angle; parallel scale is the sphere's radius. Fields marked
// in `given` keep the value they have in `camera`.
Camera resetCamera(const Box3d& bounds, Camera camera, const CameraOverrides& given);

// Throws kdswap::Error (naming `what`) when position equals the focal point, view up is zero
// or parallel to the view direction, or the angle/scale are out of range.
void validateCamera(const Camera& camera, const char* what);

// Orthonormal camera frame: forward points from the eye to the focal point.
struct CameraFrame {
    glm::dvec3 eye{0.0};
    glm::dvec3 right{1.0, 0.0, 0.0};
    glm::dvec3 up{0.0, 1.0, 0.0};
    glm::dvec3 forward{0.0, 0.0, -1.0};
    // Half extents of the image plane at unit depth (perspective: tan of the half angles) or
    // in world units (orthographic).
    double halfWidth = 1.0;
    double halfHeight = 1.0;
    bool orthographic = false;

    // The point at view depth `t` (distance along forward) seen through image-plane position
    // ndc ∈ [−1,1]² (x right, y up):
    //   perspective   p = eye + t·(forward + ndc.x·halfWidth·right + ndc.y·halfHeight·up)
    //   orthographic  p = eye + ndc.x·halfWidth·right + ndc.y·halfHeight·up + t·forward
    glm::dvec3 pointAt(glm::dvec2 ndc, double t) const;
    // Ray length per unit of view depth through ndc: |∂p/∂t| (1 for orthographic).
    double stepScale(glm::dvec2 ndc) const;
    // View depth of a world point (its distance along forward from the eye plane).
    double depthOf(glm::dvec3 p) const { return glm::dot(p - eye, forward); }
};

CameraFrame cameraFrame(const Camera& camera, double aspect /* width / height */);

// NDC of pixel centre (px, py), px ∈ [0,width) left to right, py ∈ [0,height) top to bottom.
inline glm::dvec2 pixelNdc(int px, int py, int width, int height) {
    return {(px + 0.5) / width * 2.0 - 1.0, 1.0 - (py + 0.5) / height * 2.0};
}

// Rotates the camera position about the focal point around the view-up vector as given, not
// orthogonalised to the view (vtkCamera::Azimuth, which ParaView and VTK scripts use).
Camera azimuth(const Camera& camera, double degrees);
// Rotates the position about the focal point around the view's right axis (view direction ×
// view up), then makes view up orthogonal to the new view direction (vtkCamera::Elevation
// followed by OrthogonalizeViewUp, as ParaView's interactor does).
Camera elevation(const Camera& camera, double degrees);
// Moves towards the focal point by `factor` (> 1 nearer: distance / factor), or, with a
// parallel projection, divides the parallel scale by it (vtkCamera::Dolly; ParaView's zoom).
Camera dolly(const Camera& camera, double factor);
// Moves position and focal point together in the view plane by (dx, dy) times the view's
// half-height at the focal point (x right, y up).
Camera pan(const Camera& camera, double dx, double dy);

}  // namespace kdswap
