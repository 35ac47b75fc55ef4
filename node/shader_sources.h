// The GLSL sources of node/shaders/, compiled into the library by CMakeLists.txt (one
// string per file, named after it: common.glsl → common_glsl).
#pragma once

namespace kdswap::node::shaders {

extern const char* const common_glsl;
extern const char* const raycast_frag;
extern const char* const fusion_glsl;
extern const char* const slice_frag;
extern const char* const slice_vert;
extern const char* const quad_vert;
extern const char* const proxy_vert;
extern const char* const proxy_frag;
extern const char* const gradient_comp;
extern const char* const stroke_vert;
extern const char* const stroke_frag;

}  // namespace kdswap::node::shaders
