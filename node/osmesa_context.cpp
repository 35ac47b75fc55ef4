// OSMesa context creation. Debian's libOSMesa exports the GL entry points through its own
// dispatch table, so GL_GLEXT_PROTOTYPES (defined by CMake for kdswap_node) links directly;
// the version check below makes sure the functions behind them exist.
#include "node/osmesa_context.h"

#include <GL/osmesa.h>

#include "src/log.h"

namespace kdswap::node {

OsmesaContext::OsmesaContext() {
    // Compatibility first (the issue asks for it), core as a fallback: the renderer uses only
    // core GL 4.5 features (FBOs, float textures, per-buffer blend equations).
    const int profiles[2] = {OSMESA_COMPAT_PROFILE, OSMESA_CORE_PROFILE};
    OSMesaContext context = nullptr;
    for (int profile : profiles) {
        const int attribs[] = {OSMESA_FORMAT,
                               OSMESA_RGBA,
                               OSMESA_DEPTH_BITS,
                               0,
                               OSMESA_STENCIL_BITS,
                               0,
                               OSMESA_ACCUM_BITS,
                               0,
                               OSMESA_PROFILE,
                               profile,
                               OSMESA_CONTEXT_MAJOR_VERSION,
                               4,
                               OSMESA_CONTEXT_MINOR_VERSION,
                               5,
                               0};
        context = OSMesaCreateContextAttribs(attribs, nullptr);
        if (context) break;
    }
    if (!context)
        throw Error(
            "OSMesa: cannot create an OpenGL 4.5 context (compatibility or core "
            "profile); expected Mesa with llvmpipe (try MESA_GL_VERSION_OVERRIDE=4.5)");
    context_ = context;
    makeCurrent();
    const char* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    const char* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    description_ = fmt("OpenGL ", version ? version : "?", ", ", renderer ? renderer : "?");
    GLint major = 0, minor = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    if (major * 10 + minor < 45) {
        OSMesaDestroyContext(context);
        context_ = nullptr;
        throw Error(fmt("OSMesa: got ", description_, "; expected OpenGL 4.5"));
    }
}

OsmesaContext::~OsmesaContext() {
    if (context_) OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
}

void OsmesaContext::makeCurrent() {
    // The 1×1 window buffer is never drawn to; all rendering goes to framebuffer objects.
    if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(context_), buffer_, GL_UNSIGNED_BYTE, 1, 1))
        throw Error("OSMesa: OSMesaMakeCurrent failed");
}

}  // namespace kdswap::node
