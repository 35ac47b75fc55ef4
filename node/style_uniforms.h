// A volume's style on the GPU: the shaders' `VolumeStyle` struct, declared from the parameter
// table (src/volume_parameters.h: every Real and Colour row with a uniform), and its binding.
// One struct a volume, `styles[i]`: styles[0] for a program of one volume, styles[i] for
// volume i of a fused program, so that the single and fused paths read the same members.
#pragma once

#include <string>

#include "node/program_cache.h"
#include "src/render_style.h"

namespace kdswap::node {

// The GLSL declaration: `struct VolumeStyle {...}; uniform VolumeStyle styles[VOLUMES];`, one a
// volume of the frame. Prepended to every fragment shader after the variant's defines.
const std::string& styleDeclarations();

// Binds `style` as styles[index] of `program`.
void bindStyle(Program& program, const VolumeStyle& style, int index);

}  // namespace kdswap::node
