// Compiling and linking the renderer's program variants (see program_cache.h).
#include "node/program_cache.h"

#include <GL/glext.h>

#include <vector>

#include "node/shader_sources.h"
#include "node/stroke_layer.h"
#include "node/style_uniforms.h"
#include "src/log.h"

namespace kdswap::node {
namespace {

GLuint compile(GLenum type, const std::vector<const char*>& sources, const std::string& what) {
    const GLuint shader = glCreateShader(type);
    glShaderSource(shader, static_cast<GLsizei>(sources.size()), sources.data(), nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[8192] = {0};
        glGetShaderInfoLog(shader, sizeof log, nullptr, log);
        glDeleteShader(shader);
        throw Error(fmt("OSMesa: compiling the ", what, " shader failed: ", log));
    }
    return shader;
}

// Links the compiled `shaders` into a program and deletes them. Throws kdswap::Error with the
// linker's log, naming `what`, when that fails.
GLuint link(const std::vector<GLuint>& shaders, const std::string& what) {
    const GLuint program = glCreateProgram();
    for (GLuint shader : shaders) glAttachShader(program, shader);
    glLinkProgram(program);
    for (GLuint shader : shaders) glDeleteShader(shader);
    GLint ok = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[8192] = {0};
        glGetProgramInfoLog(program, sizeof log, nullptr, log);
        glDeleteProgram(program);
        throw Error(fmt("OSMesa: linking the ", what, " program failed: ", log));
    }
    return program;
}

}  // namespace

GLuint linkComputeProgram(const char* source, const std::string& what) {
    return link({compile(GL_COMPUTE_SHADER, {"#version 450 core\n", source}, what)}, what);
}

std::string ShaderVariant::defines() const {
    const auto line = [](const char* name, int value) {
        return fmt("#define ", name, " ", value, "\n");
    };
    std::string s = "#version 450 core\n";
    s += line("METHOD_SLICE", method == RenderMethod::Slice);
    s += line("CAP_PASS", capPass);
    s += line("PROXY_PASS", proxyPass);
    s += line("PROXY", proxy);
    s += line("ORTHO", orthographic);
    s += line("PREINT", preintegrated);
    s += line("PROJECTION", static_cast<int>(projection));
    s += line("CLIP_PLANES", clipPlanes);
    s += line("CLIP_BOX", clipBox);
    s += line("CAPPING", capping);
    s += line("WITH_DEPTH", withDepth);
    s += line("LEAP", leap);
    s += line("COUNT_SAMPLES", countSamples);
    s += line("FRONT", front);
    s += line("STROKES", strokes);
    s += line("STROKE_PASS", strokePass);
    s += line("STROKE_SLOTS", static_cast<int>(StrokeLayer::kSlotsPerPixel));
    s += line("FUSED", fused);
    s += line("VOLUMES", volumes);
    s += line("FUSION_MODE", fusionMode);
    for (int i = 0; i < volumes; ++i)
        s += line(fmt("LAYER_FEATURES_", i).c_str(), layerFeatures[i]);
    return s;
}

GLint Program::location(const char* name) {
    const auto it = locations_.find(name);
    if (it != locations_.end()) return it->second;
    const GLint loc = glGetUniformLocation(id_, name);
    locations_.emplace(name, loc);
    return loc;
}

ProgramCache::~ProgramCache() {
    for (auto& [key, program] : programs_) glDeleteProgram(program.id());
}

Program& ProgramCache::get(const ShaderVariant& variant) {
    const std::string key = variant.defines();
    const auto it = programs_.find(key);
    if (it != programs_.end()) return it->second;
    const bool slicing = variant.method == RenderMethod::Slice && !variant.capPass;
    const char* header = key.c_str();
    const char* vertex = variant.proxyPass    ? shaders::proxy_vert
                         : variant.strokePass ? shaders::stroke_vert
                         : slicing            ? shaders::slice_vert
                                              : shaders::quad_vert;
    const GLuint vs = compile(GL_VERTEX_SHADER, {header, vertex}, "vertex");
    const char* body = variant.strokePass                      ? shaders::stroke_frag
                       : variant.method == RenderMethod::Slice ? shaders::slice_frag
                                                               : shaders::raycast_frag;
    GLuint fs = 0;
    try {
        if (variant.proxyPass)
            fs = compile(GL_FRAGMENT_SHADER, {header, shaders::proxy_frag}, "proxy");
        else
            fs = compile(GL_FRAGMENT_SHADER,
                         {header, styleDeclarations().c_str(), shaders::common_glsl,
                          shaders::fusion_glsl, body},
                         methodName(variant.method));
    } catch (...) {
        glDeleteShader(vs);
        throw;
    }
    const GLuint program = link({vs, fs}, methodName(variant.method));
    return programs_.emplace(key, Program(program)).first->second;
}

}  // namespace kdswap::node
