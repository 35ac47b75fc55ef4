// The shaders' per-volume style struct and its binding, from the parameter table (see
// style_uniforms.h).
#include "node/style_uniforms.h"

#include <GL/gl.h>
#include <GL/glext.h>

#include "src/log.h"
#include "src/volume_parameters.h"

namespace kdswap::node {

const std::string& styleDeclarations() {
    static const std::string text = [] {
        std::string s = "struct VolumeStyle {\n";
        for (const VolumeParameter& p : volumeParameters()) {
            if (!p.uniform) continue;
            KDSWAP_CHECK(p.kind == ParameterKind::Real || p.kind == ParameterKind::Colour);
            s += fmt("    ", p.kind == ParameterKind::Real ? "float " : "vec3 ", p.uniform, ";\n");
        }
        // What the table's custom rows hold: the light, and the depth range of depth cueing
        // (the volume's, resolved by the host each frame, or the user's).
        s +=
            "    bool headlight;  // the light sits at the eye: towards it is V, along every ray\n";
        s += "    vec3 lightDir;   // towards the light, world (a world light)\n";
        s += "    float cueNearDepth;\n";
        s += "    float cueFarDepth;\n";
        s += "};\n";
        s += "uniform VolumeStyle styles[VOLUMES];\n";
        return s;
    }();
    return text;
}

void bindStyle(Program& program, const VolumeStyle& style, int index) {
    const GLuint id = program.id();
    const std::string at = fmt("styles[", index, "].");
    const auto loc = [&](const char* member) { return program.location((at + member).c_str()); };
    VolumeStyle& st = const_cast<VolumeStyle&>(style);  // the accessors only read here
    for (const VolumeParameter& p : volumeParameters()) {
        if (!p.uniform) continue;
        if (p.kind == ParameterKind::Real)
            glProgramUniform1f(id, loc(p.uniform), p.real(st));
        else
            glProgramUniform3fv(id, loc(p.uniform), 1, &p.colour(st).x);
    }
    glProgramUniform1i(id, loc("headlight"), style.lighting.headlight ? 1 : 0);
    const glm::vec3 dir = glm::normalize(style.lighting.direction);
    glProgramUniform3f(id, loc("lightDir"), dir.x, dir.y, dir.z);
    glProgramUniform1f(id, loc("cueNearDepth"), style.depthCue.near);
    glProgramUniform1f(id, loc("cueFarDepth"), style.depthCue.far);
}

}  // namespace kdswap::node
