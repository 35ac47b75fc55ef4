// Renders one brick with OSMesa 3D-texture slicing. Every GL/OSMesa type stays inside the .cpp.
//
// Slices are view-aligned polygons where the global slicing planes — view depths t_k = k·Δs
// for integer k, the same on every rank — cut the brick's owned region (grown by a quarter
// voxel). The fragment shader recomputes the sample point from the pixel centre and t_k
// exactly as CameraFrame::pointAt does, and keeps it only when it lies in the brick's owned
// region (half-open, closed at the volume's upper faces), so every sample of the whole volume
// is drawn by exactly one brick. Post-classification: interpolate, then look up the transfer
// function; opacity is corrected for the ray step, α' = 1 − (1 − α)^(Δs_ray/u), and colour
// premultiplied. Slices blend back to front with C = Cs + (1 − αs)·Cd into an RGBA32F target.
// Empty space is skipped exactly: the polygons cover only the bounding box of the brick's 8³
// texel cells whose value range the transfer function maps to non-zero opacity.
#pragma once

#include <memory>

#include "src/image.h"
#include "src/render_params.h"
#include "src/resample.h"
#include "src/transfer_function.h"
#include "src/volume.h"

namespace kdswap::node {

// Sets LP_NUM_THREADS to `threads` unless the user has set it. Call before the first context.
void setRenderThreads(int threads);

struct BrickImage {
    Image image;  // full frame, premultiplied RGBA (+ depth when asked); zero outside `rect`
    Rect rect;    // screen rectangle the brick covers; empty when the brick draws nothing
};

class VolumeRenderer {
  public:
    // Creates the OSMesa context (GL 4.5 compatibility). Throws kdswap::Error if it cannot.
    VolumeRenderer();
    ~VolumeRenderer();
    VolumeRenderer(const VolumeRenderer&) = delete;
    VolumeRenderer& operator=(const VolumeRenderer&) = delete;

    // Uploads the brick's samples as a 3D texture (NaN samples become transparent).
    // `volume` gives the world transform (origin, spacing) and the global dims.
    void setBrick(const ResampledBrick& brick, const VolumeInfo& volume);

    // Renders the brick for `params` with `tf`. A brick whose value range maps to zero
    // opacity returns an empty rect without GL work.
    BrickImage render(const RenderParams& params, const TransferFunction& tf);

    // "OpenGL 4.5 (Compatibility Profile) Mesa 22.3 ... llvmpipe" for logs.
    std::string glDescription() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace kdswap::node
