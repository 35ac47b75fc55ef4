// This machine's texture-sampling peak through OSMesa: the rate at which a fragment shader that
// does nothing but march rays through a 256³ GL_R32F 3D texture takes trilinear samples — the
// ceiling any GPU ray caster on this machine works against. `kdswap bench render` reports each
// method's and style's samples a second as a fraction of it.
#pragma once

namespace kdswap::node {

struct TexturePeak {
    double samplesPerSecond = 0.0;       // trilinear 3D samples, nothing else
    double withTransferPerSecond = 0.0;  // plus a 1D transfer-function lookup and the over blend
    int threads = 0;                     // LP_NUM_THREADS in effect (0: llvmpipe's default)
};

// Renders a 512² quad a few times, 128 samples a fragment along parallel rays; best of the runs.
// Throws kdswap::Error when no GL context can be made.
TexturePeak measureTexturePeak();

}  // namespace kdswap::node
