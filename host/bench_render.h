// `kdswap bench render`: one process renders the whole volume as one brick with every core's
// llvmpipe threads, once per variant (method × classification × style, and the techniques
// switched off one at a time), and reports each one's render time, volume samples and samples
// a second as a fraction of this machine's texture-sampling peak (node/texture_peak.h),
// measured in the same run. docs/PERFORMANCE.md quotes it.
#pragma once

namespace kdswap::host {

// argv: kdswap bench render [--timed N] [--bricks N] [--variants default|styles|techniques|all]
// [--json FILE] followed by any `kdswap render` options (the scene to render). --bricks N renders
// the N bricks of the k-d decomposition one after another in this process. Returns the exit code.
int runBenchRender(int argc, char** argv);

}  // namespace kdswap::host
