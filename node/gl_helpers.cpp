// Small GL helpers (see gl_helpers.h).
#include "node/gl_helpers.h"

#include "src/log.h"

namespace kdswap::node {

void checkGl(const char* what) {
    const GLenum e = glGetError();
    if (e == GL_OUT_OF_MEMORY) throw Error(fmt("OpenGL: out of memory in ", what));
    if (e != GL_NO_ERROR) throw Error(fmt("OpenGL: error 0x", std::hex, e, " in ", what));
}

void textureParameters(GLenum target, GLint filter) {
    glTexParameteri(target, GL_TEXTURE_MIN_FILTER, filter);
    glTexParameteri(target, GL_TEXTURE_MAG_FILTER, filter);
    glTexParameteri(target, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(target, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexParameteri(target, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
    glTexParameteri(target, GL_TEXTURE_MAX_LEVEL, 0);
}

std::uint64_t hashBytes(const void* data, std::size_t size, std::uint64_t h) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) h = (h ^ p[i]) * 1099511628211u;
    return h;
}

}  // namespace kdswap::node
