// An off-screen OpenGL context from OSMesa (llvmpipe): GL 4.5 compatibility profile, current
// on a 1×1 buffer; rendering goes to framebuffer objects. Node-internal: no GL type leaks out
// of node/.
#pragma once

#include <string>

namespace kdswap::node {

class OsmesaContext {
  public:
    // Creates the context, trying GL 4.5 compatibility, then 4.5 core. Throws kdswap::Error
    // naming what was tried when neither exists.
    OsmesaContext();
    ~OsmesaContext();
    OsmesaContext(const OsmesaContext&) = delete;
    OsmesaContext& operator=(const OsmesaContext&) = delete;

    // Makes this context current on the calling thread (several may exist in one process).
    void makeCurrent();
    // GL_VERSION and GL_RENDERER, e.g. "4.5 (Compatibility Profile) Mesa 22.3.6, llvmpipe …".
    const std::string& description() const { return description_; }

  private:
    void* context_ = nullptr;  // OSMesaContext
    unsigned char buffer_[4] = {0, 0, 0, 0};
    std::string description_;
};

}  // namespace kdswap::node
