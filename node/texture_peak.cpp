// The texture-sampling microbenchmark (see texture_peak.h).
#include "node/texture_peak.h"

#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "node/osmesa_context.h"
#include "src/clock.h"
#include "src/log.h"

namespace kdswap::node {
namespace {

constexpr int kSize = 512, kTexture = 256, kSteps = 128;

const char* kVertex = R"(#version 450 core
layout(location = 0) in vec2 position;
void main() { gl_Position = vec4(position, 0.0, 1.0); }
)";

// Parallel rays through a smooth field, one step a texel: the access pattern of a ray caster.
const char* kFragment = R"(#version 450 core
uniform sampler3D volume;
uniform sampler1D transfer;
uniform int steps;
out vec4 colour;
void main() {
    vec3 p = vec3(gl_FragCoord.xy / 512.0, 0.02);
    vec3 d = normalize(vec3(0.3, 0.2, 1.0)) / 256.0;
    vec4 acc = vec4(0.0);
    for (int i = 0; i < steps; ++i) {
        float v = textureLod(volume, p + float(i) * d, 0.0).r;
#if WITH_TRANSFER
        vec4 c = textureLod(transfer, v, 0.0);
        acc += (1.0 - acc.a) * vec4(c.rgb * c.a, c.a);
#else
        acc.r += v;
#endif
    }
    colour = acc;
}
)";

GLuint compile(GLenum type, const std::string& source) {
    const GLuint s = glCreateShader(type);
    const char* text = source.c_str();
    glShaderSource(s, 1, &text, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) throw Error("OSMesa: the texture-peak shader does not compile");
    return s;
}

double timeProgram(bool withTransfer) {
    const std::string fs = std::string(kFragment).insert(
        std::string(kFragment).find('\n') + 1,
        withTransfer ? "#define WITH_TRANSFER 1\n" : "#define WITH_TRANSFER 0\n");
    const GLuint program = glCreateProgram();
    const GLuint vs = compile(GL_VERTEX_SHADER, kVertex), f = compile(GL_FRAGMENT_SHADER, fs);
    glAttachShader(program, vs);
    glAttachShader(program, f);
    glLinkProgram(program);
    glDeleteShader(vs);
    glDeleteShader(f);
    glUseProgram(program);
    glUniform1i(glGetUniformLocation(program, "volume"), 0);
    glUniform1i(glGetUniformLocation(program, "transfer"), 1);
    glUniform1i(glGetUniformLocation(program, "steps"), kSteps);
    double best = 1e30;
    for (int run = 0; run < 5; ++run) {
        const auto t = Clock::now();
        glDrawArrays(GL_TRIANGLES, 0, 6);
        glFinish();
        best = std::min(best, secondsSince(t));
    }
    glDeleteProgram(program);
    return double(kSize) * kSize * kSteps / best;
}

}  // namespace

TexturePeak measureTexturePeak() {
    OsmesaContext context;
    GLuint fbo = 0, colour = 0, vao = 0, vbo = 0, textures[2] = {0, 0};
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glGenRenderbuffers(1, &colour);
    glBindRenderbuffer(GL_RENDERBUFFER, colour);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA32F, kSize, kSize);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour);
    glViewport(0, 0, kSize, kSize);

    std::vector<float> field(static_cast<std::size_t>(kTexture) * kTexture * kTexture);
    for (int z = 0, i = 0; z < kTexture; ++z)
        for (int y = 0; y < kTexture; ++y)
            for (int x = 0; x < kTexture; ++x, ++i)
                field[i] = 0.5f + 0.5f * std::sin(0.05f * x) * std::cos(0.07f * y + 0.03f * z);
    glGenTextures(2, textures);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_3D, textures[0]);
    glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAX_LEVEL, 0);
    glTexImage3D(GL_TEXTURE_3D, 0, GL_R32F, kTexture, kTexture, kTexture, 0, GL_RED, GL_FLOAT,
                 field.data());
    std::vector<float> table(4 * 1024, 0.01f);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_1D, textures[1]);
    glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_MAX_LEVEL, 0);
    glTexImage1D(GL_TEXTURE_1D, 0, GL_RGBA32F, 1024, 0, GL_RGBA, GL_FLOAT, table.data());
    glActiveTexture(GL_TEXTURE0);

    const float quad[12] = {-1, -1, 1, -1, 1, 1, -1, -1, 1, 1, -1, 1};
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glGenBuffers(1, &vbo);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, sizeof quad, quad, GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);

    TexturePeak peak;
    peak.samplesPerSecond = timeProgram(false);
    peak.withTransferPerSecond = timeProgram(true);
    const char* threads = std::getenv("LP_NUM_THREADS");
    peak.threads = threads ? std::atoi(threads) : 0;
    glDeleteTextures(2, textures);
    glDeleteBuffers(1, &vbo);
    glDeleteVertexArrays(1, &vao);
    glDeleteRenderbuffers(1, &colour);
    glDeleteFramebuffers(1, &fbo);
    if (glGetError() != GL_NO_ERROR) throw Error("OpenGL: error in the texture-peak benchmark");
    return peak;
}

}  // namespace kdswap::node
