// The stroke pass's per-pixel fragment slots (see stroke_layer.h).
#include "node/stroke_layer.h"

#include <GL/glext.h>

#include <algorithm>
#include <cstddef>

#include "node/gl_helpers.h"
#include "src/log.h"

namespace kdswap::node {

StrokeLayer::StrokeLayer() {
    glGenVertexArrays(1, &vao_);
    glBindVertexArray(vao_);
    glGenBuffers(1, &vbo_);
    glBindBuffer(GL_ARRAY_BUFFER, vbo_);
    const GLsizei stride = sizeof(StrokeVertex);
    const auto attrib = [&](GLuint i, GLint n, std::size_t offset) {
        glEnableVertexAttribArray(i);
        glVertexAttribPointer(i, n, GL_FLOAT, GL_FALSE, stride, bufferOffset(offset));
    };
    attrib(0, 4, offsetof(StrokeVertex, position));
    attrib(1, 1, offsetof(StrokeVertex, depth));
    attrib(2, 4, offsetof(StrokeVertex, rgba));
    attrib(3, 1, offsetof(StrokeVertex, across));
    glBindVertexArray(0);
    glGenTextures(1, &counts_);
    glGenBuffers(1, &slots_);
    checkGl("stroke layer");
}

StrokeLayer::~StrokeLayer() {
    glDeleteVertexArrays(1, &vao_);
    glDeleteBuffers(1, &vbo_);
    glDeleteTextures(1, &counts_);
    glDeleteBuffers(1, &slots_);
}

void StrokeLayer::ensure(int w, int h) {
    if (w <= w_ && h <= h_) return;
    w_ = std::max(w, w_);
    h_ = std::max(h, h_);
    glBindTexture(GL_TEXTURE_2D, counts_);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R32UI, w_, h_, 0, GL_RED_INTEGER, GL_UNSIGNED_INT, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, slots_);
    glBufferData(GL_SHADER_STORAGE_BUFFER, static_cast<GLsizeiptr>(w_) * h_ * kSlotsPerPixel * 16,
                 nullptr, GL_DYNAMIC_COPY);
}

void StrokeLayer::draw(GLuint program, const std::vector<StrokeVertex>& triangles, int W, int H,
                       const Rect& rect, bool pencil) {
    const int w = rect.width(), h = rect.height();
    ensure(w, h);
    const GLuint zero = 0;
    glClearTexSubImage(counts_, 0, 0, 0, 0, w, h, 1, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    glBindImageTexture(1, counts_, 0, GL_FALSE, 0, GL_READ_WRITE, GL_R32UI);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, slots_);
    glUseProgram(program);
    glUniform1i(glGetUniformLocation(program, "pencil"), pencil ? 1 : 0);
    glUniform1i(glGetUniformLocation(program, "strokeRowLength"), w);
    // The whole frame's viewport, offset by the rectangle's origin: window = frame pixel −
    // origin, an integer shift that leaves every brick's rasterization of a triangle the same.
    glViewport(-rect.x0, -rect.y0, W, H);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glDisable(GL_BLEND);
    glBindVertexArray(vao_);
    glBindBuffer(GL_ARRAY_BUFFER, vbo_);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(triangles.size() * sizeof(StrokeVertex)),
                 triangles.data(), GL_STREAM_DRAW);
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(triangles.size()));
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glViewport(0, 0, w, h);
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
    glBindVertexArray(0);
    checkGl("stroke pass");
}

long long StrokeLayer::overflowed(int w, int h) const {
    // The counts of the last draw: a pixel past its slots lost the fragments beyond them.
    std::vector<GLuint> counts(static_cast<std::size_t>(w_) * h_);
    glBindTexture(GL_TEXTURE_2D, counts_);
    glGetTexImage(GL_TEXTURE_2D, 0, GL_RED_INTEGER, GL_UNSIGNED_INT, counts.data());
    long long pixels = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            pixels += counts[static_cast<std::size_t>(y) * w_ + x] > kSlotsPerPixel;
    return pixels;
}

}  // namespace kdswap::node
