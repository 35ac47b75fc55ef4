// Small GL helpers the brick renderer's files share: the GL error check, the texture
// parameters every texture here uses, a buffer offset as GL takes it, and the hash that tells
// whether a table changed since it was uploaded. Node-internal: GL types stay in node/.
#pragma once

#include <GL/gl.h>

#include <cstddef>
#include <cstdint>

namespace kdswap::node {

// Throws kdswap::Error naming `what` when GL reports an error.
void checkGl(const char* what);

// Min/mag filter `filter`, clamp to edge on every axis, one mip level.
void textureParameters(GLenum target, GLint filter);

// GL takes a vertex attribute's offset into the bound buffer as a pointer.
inline const void* bufferOffset(std::size_t bytes) {
    return reinterpret_cast<const void*>(bytes);  // NOLINT(performance-no-int-to-ptr)
}

// FNV-1a over bytes, continuing from `h`.
std::uint64_t hashBytes(const void* data, std::size_t size, std::uint64_t h = 1469598103934665603u);

}  // namespace kdswap::node
