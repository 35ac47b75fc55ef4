// The frame's volumes' textures, tables, occupancy and uniforms (see layer_textures.h).
#include "node/layer_textures.h"

#include <GL/glext.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "node/gl_helpers.h"
#include "node/style_uniforms.h"
#include "src/log.h"

namespace kdswap::node {
namespace {

std::string indexed(const char* name, int i) { return fmt(name, "[", i, "]"); }

// The table of a view, or an empty one.
template <class T>
const std::vector<T>& orEmpty(const std::vector<T>* v) {
    static const std::vector<T> none;
    return v ? *v : none;
}

// A scalar layer's table as the transfer function it samples.
TransferFunction transferOf(const VolumeLayer& p, const LayerTables& t) {
    return TransferFunction(p.tfRangeMin, p.tfRangeMax, *t.table);
}

}  // namespace

bool layerNeedsGradient(const VolumeLayer& layer) {
    const VolumeStyle& st = layer.style;
    return layer.visible && st.projection == Projection::Composite &&
           (st.shading != Shading::None || st.silhouettes.enabled || st.gradientOpacity ||
            st.isoCount > 0);
}

LayerTextures::~LayerTextures() {
    for (Layer& l : layers_) {
        if (l.ownsVolume) glDeleteTextures(1, &l.volume);
        glDeleteTextures(1, &l.mask);
        glDeleteTextures(1, &l.table);
        glDeleteTextures(1, &l.aux);
        glDeleteTextures(1, &l.rate);
    }
}

void LayerTextures::uploadValues(Layer& l, const ResampledBrick& brick) {
    l.cells = EmptySpaceGrid(brick);
    l.layout.dims = brick.dims;
    l.layout.indexDomain = brick.indexDomain;
    l.layout.ownedIndexRegion = brick.ownedIndexRegion;
    l.layout.minValue = brick.minValue;
    l.layout.maxValue = brick.maxValue;
    l.minValue = brick.minValue;
    l.maxValue = brick.maxValue;
    const glm::ivec3 d = brick.dims;
    glActiveTexture(GL_TEXTURE0);
    if (l.ownsVolume) {
        glBindTexture(GL_TEXTURE_3D, l.volume);
        glTexImage3D(GL_TEXTURE_3D, 0, GL_R32F, d.x, d.y, d.z, 0, GL_RED, GL_FLOAT,
                     brick.values.data());
    }
    if (l.label) {
        std::vector<std::uint8_t> region(brick.values.size());
        for (std::size_t i = 0; i < region.size(); ++i)
            region[i] = std::isfinite(brick.values[i]) && brick.values[i] != 0.0f ? 255 : 0;
        glBindTexture(GL_TEXTURE_3D, l.mask);
        glTexImage3D(GL_TEXTURE_3D, 0, GL_R8, d.x, d.y, d.z, 0, GL_RED, GL_UNSIGNED_BYTE,
                     region.data());
        l.layout.minValue = 0.0f;
        l.layout.maxValue = 1.0f;
    }
    // New texels, new gradients (rebuilt when a style next needs them) and a new occupancy.
    l.gradient.reset();
    ++generation_;
    const GLenum error = glGetError();
    if (error != GL_NO_ERROR) throw Error(fmt("OSMesa: volume upload: GL error ", error));
}

void LayerTextures::upload(Layer& l, const ResampledBrick& brick, bool label) {
    l.label = label;
    glActiveTexture(GL_TEXTURE0);
    if (l.ownsVolume) glGenTextures(1, &l.volume);
    // A label map is sampled nearest: a sample takes one label, never a blend of two.
    glBindTexture(GL_TEXTURE_3D, l.volume);
    textureParameters(GL_TEXTURE_3D, label ? GL_NEAREST : GL_LINEAR);
    if (label) {
        glGenTextures(1, &l.mask);
        glBindTexture(GL_TEXTURE_3D, l.mask);
        textureParameters(GL_TEXTURE_3D, GL_LINEAR);
    }
    glGenTextures(1, &l.table);
    glBindTexture(GL_TEXTURE_1D, l.table);
    // Scalar tables interpolate between entries (TransferFunction::lookup); label tables are
    // read by texelFetch.
    textureParameters(GL_TEXTURE_1D, label ? GL_NEAREST : GL_LINEAR);
    glGenTextures(1, &l.aux);
    glBindTexture(GL_TEXTURE_1D, l.aux);
    textureParameters(GL_TEXTURE_1D, GL_LINEAR);
    glGenTextures(1, &l.rate);
    glBindTexture(GL_TEXTURE_3D, l.rate);
    textureParameters(GL_TEXTURE_3D, GL_LINEAR);
    uploadValues(l, brick);
}

void LayerTextures::replace(int i, const ResampledBrick& brick) {
    KDSWAP_CHECK(i >= 0 && i < count());
    Layer& l = layers_[static_cast<std::size_t>(i)];
    KDSWAP_CHECK(brick.dims == l.layout.dims);
    uploadValues(l, brick);
}

void LayerTextures::setRate(int i, const ResampledBrick& rate) {
    KDSWAP_CHECK(i >= 0 && i < count());
    Layer& l = layers_[static_cast<std::size_t>(i)];
    KDSWAP_CHECK(rate.dims == l.layout.dims);
    const glm::ivec3 d = rate.dims;
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_3D, l.rate);
    glTexImage3D(GL_TEXTURE_3D, 0, GL_R32F, d.x, d.y, d.z, 0, GL_RED, GL_FLOAT, rate.values.data());
    l.hasRate = true;
    const GLenum error = glGetError();
    if (error != GL_NO_ERROR) throw Error(fmt("OSMesa: rate upload: GL error ", error));
}

void LayerTextures::setFirst(GLuint volumeTexture, const ResampledBrick& brick, glm::dvec3 spacing,
                             bool label) {
    layers_.clear();
    spacing_ = spacing;
    layers_.emplace_back();
    layers_.back().volume = volumeTexture;
    upload(layers_.back(), brick, label);
}

void LayerTextures::add(const ResampledBrick& brick, bool label) {
    KDSWAP_CHECK(!layers_.empty());
    KDSWAP_CHECK(brick.dims == layers_[0].layout.dims);
    KDSWAP_CHECK_LT(count(), kMaxVolumes);
    layers_.emplace_back();
    layers_.back().ownsVolume = true;
    upload(layers_.back(), brick, label);
}

bool LayerTextures::anyVisible(const RenderParams& params, const std::vector<LayerTables>& tables,
                               double widen) const {
    KDSWAP_CHECK_EQ(static_cast<int>(tables.size()), count());
    if (params.layers[0].style.projection != Projection::Composite) return true;
    for (int i = 0; i < count(); ++i) {
        const VolumeLayer& p = params.layers[i];
        const Layer& l = layers_[static_cast<std::size_t>(i)];
        if (!p.visible) continue;
        const std::vector<glm::vec4>& table = *tables[static_cast<std::size_t>(i)].table;
        const double lo = l.minValue, hi = l.maxValue;
        if (p.label) {
            const int first = std::max(0, static_cast<int>(std::floor(lo)));
            const int last =
                std::min(static_cast<int>(table.size()) - 1, static_cast<int>(std::ceil(hi)));
            for (int v = first; v <= last; ++v)
                if (table[static_cast<std::size_t>(v)].a > 0.0f) return true;
            continue;
        }
        if (transferOf(p, tables[static_cast<std::size_t>(i)]).maxOpacity(lo - widen, hi + widen) >
            0.0f)
            return true;
        for (int j = 0; j < p.style.isoCount; ++j)
            if (p.style.iso[j].value >= lo && p.style.iso[j].value <= hi) return true;
    }
    return false;
}

bool LayerTextures::updateOccupancy(const RenderParams& params,
                                    const std::vector<LayerTables>& tables, double widen) {
    KDSWAP_CHECK_EQ(static_cast<int>(tables.size()), count());
    const bool composite = params.layers[0].style.projection == Projection::Composite;
    std::uint64_t key = hashBytes(&generation_, sizeof generation_);
    key = hashBytes(&composite, sizeof composite, hashBytes(&widen, sizeof widen, key));
    for (int i = 0; i < count() && composite; ++i) {
        const VolumeLayer& p = params.layers[i];
        const std::vector<glm::vec4>& table = *tables[static_cast<std::size_t>(i)].table;
        key = hashBytes(table.data(), table.size() * sizeof(glm::vec4), key);
        key = hashBytes(&p.tfRangeMin, 2 * sizeof(double), key);
        const int isoCount = p.label ? 0 : p.style.isoCount;
        key = hashBytes(&p.visible, sizeof p.visible, hashBytes(&isoCount, sizeof isoCount, key));
        for (int j = 0; j < isoCount; ++j)
            key = hashBytes(&p.style.iso[j].value, sizeof(float), key);
    }
    if (key == occupancyKey_ && !occupancy_.empty()) return false;
    occupancyKey_ = key;
    if (!composite) {
        occupancy_ = layers_[0].cells.finiteCells();
        return true;
    }
    occupancy_.assign(layers_[0].cells.cellCount(), 0);
    for (int i = 0; i < count(); ++i) {
        const VolumeLayer& p = params.layers[i];
        const Layer& l = layers_[static_cast<std::size_t>(i)];
        if (!p.visible) continue;
        const std::vector<glm::vec4>& table = *tables[static_cast<std::size_t>(i)].table;
        if (p.label) {
            // Nearest sampling reads one of the texels a cell's range covers: a cell shows
            // something when a label in its range has opacity.
            const std::vector<glm::vec2>& ranges = l.cells.ranges();
            for (std::size_t c = 0; c < ranges.size(); ++c) {
                if (occupancy_[c] || !(ranges[c].x <= ranges[c].y)) continue;
                const int lo = std::max(0, static_cast<int>(std::floor(ranges[c].x)));
                const int hi = std::min(static_cast<int>(table.size()) - 1,
                                        static_cast<int>(std::ceil(ranges[c].y)));
                for (int v = lo; v <= hi && !occupancy_[c]; ++v)
                    occupancy_[c] = table[static_cast<std::size_t>(v)].a > 0.0f;
            }
        } else {
            // Cells holding one of its isovalues are marched too.
            float isoValues[kMaxIsosurfaces];
            for (int j = 0; j < p.style.isoCount; ++j) isoValues[j] = p.style.iso[j].value;
            const std::vector<std::uint8_t> mine =
                l.cells.occupancy(transferOf(p, tables[static_cast<std::size_t>(i)]), widen,
                                  isoValues, p.style.isoCount);
            for (std::size_t c = 0; c < occupancy_.size(); ++c) occupancy_[c] |= mine[c];
        }
    }
    return true;
}

void LayerTextures::update(const RenderParams& params, const std::vector<LayerTables>& tables) {
    KDSWAP_CHECK_EQ(static_cast<int>(tables.size()), count());
    for (int i = 0; i < count(); ++i) {
        Layer& l = layers_[static_cast<std::size_t>(i)];
        const VolumeLayer& p = params.layers[i];
        const LayerTables& t = tables[static_cast<std::size_t>(i)];
        KDSWAP_CHECK_EQ(p.label, l.label);
        KDSWAP_CHECK(t.table != nullptr && !t.table->empty());
        const auto& table = *t.table;
        const std::uint64_t h = hashBytes(table.data(), table.size() * sizeof(glm::vec4));
        if (h != l.tableHash) {
            glActiveTexture(GL_TEXTURE0);
            glBindTexture(GL_TEXTURE_1D, l.table);
            glTexImage1D(GL_TEXTURE_1D, 0, GL_RGBA32F, static_cast<GLsizei>(table.size()), 0,
                         GL_RGBA, GL_FLOAT, table.data());
            l.tableHash = h;
        }
        // (weight, temporal colour weight, temporal opacity): one table, each channel over
        // its own domain (the weighting volume's value, the rate).
        const auto& weight = orEmpty(t.weight);
        const auto& temporal = orEmpty(t.temporal);
        const auto& gradient = orEmpty(t.gradient);
        if (p.style.gradientOpacity && !p.label)
            KDSWAP_CHECK_EQ(static_cast<int>(gradient.size()), GradientOpacity::kTableSize);
        static_assert(GradientOpacity::kTableSize == kWeightTableSize);
        std::vector<glm::vec4> aux(kWeightTableSize, glm::vec4(1.0f, 0.0f, 1.0f, 1.0f));
        for (std::size_t k = 0; k < aux.size(); ++k) {
            if (!weight.empty()) aux[k].r = weight[k];
            if (!temporal.empty()) aux[k].g = temporal[k].x, aux[k].b = temporal[k].y;
            if (!gradient.empty()) aux[k].a = gradient[k];
        }
        const std::uint64_t a = hashBytes(aux.data(), aux.size() * sizeof(glm::vec4));
        if (a != l.auxHash) {
            glActiveTexture(GL_TEXTURE0);
            glBindTexture(GL_TEXTURE_1D, l.aux);
            glTexImage1D(GL_TEXTURE_1D, 0, GL_RGBA32F, kWeightTableSize, 0, GL_RGBA, GL_FLOAT,
                         aux.data());
            l.auxHash = a;
        }
        if (p.temporal && !l.hasRate)
            throw Error(fmt("fused volume ", i, ": temporal enhancement without its rates"));
        if (layerNeedsGradient(p) && !l.gradient) buildGradient(l);
    }
    const GLenum error = glGetError();
    if (error != GL_NO_ERROR) throw Error(fmt("OSMesa: fused tables: GL error ", error));
}

void LayerTextures::buildGradient(Layer& l) {
    l.gradient = std::make_unique<GradientTexture>();
    l.gradient->build(l.label ? l.mask : l.volume, l.layout.dims,
                      gradientSteps(l.layout, spacing_));
}

GradientTexture& LayerTextures::gradient(int i) {
    KDSWAP_CHECK(i >= 0 && i < count());
    Layer& l = layers_[static_cast<std::size_t>(i)];
    if (!l.gradient) buildGradient(l);
    return *l.gradient;
}

void LayerTextures::bind(int firstUnit) const {
    for (int i = 0; i < count(); ++i) {
        const Layer& l = layers_[static_cast<std::size_t>(i)];
        const int unit = firstUnit + kUnitsPerLayer * i;
        const std::pair<GLenum, GLuint> textures[kUnitsPerLayer] = {
            {GL_TEXTURE_3D, l.volume},
            {GL_TEXTURE_1D, l.table},
            {GL_TEXTURE_3D, l.gradient ? l.gradient->id() : GLuint(0)},
            {GL_TEXTURE_1D, l.aux},
            {GL_TEXTURE_3D, l.rate}};
        for (int t = 0; t < kUnitsPerLayer; ++t) {
            glActiveTexture(GL_TEXTURE0 + unit + t);
            glBindTexture(textures[t].first, textures[t].second);
        }
    }
    glActiveTexture(GL_TEXTURE0);
}

int LayerTextures::features(int i, const VolumeLayer& p) const {
    const Layer& l = layers_[static_cast<std::size_t>(i)];
    const bool gradient = layerNeedsGradient(p) && l.gradient;
    return (p.visible ? 1 : 0) | (p.label ? 2 : 0) | (p.weightBy >= 0 ? 4 : 0) |
           (gradient ? 8 : 0) | (p.temporal && l.hasRate ? 16 : 0) |
           (gradient && p.style.silhouettes.enabled ? 32 : 0) |
           (p.visible && p.style.depthCue.enabled ? 64 : 0) |
           ((gradient ? static_cast<int>(p.style.shading) : 0) << 7) |
           (gradient && p.style.gradientOpacity ? 512 : 0) |
           ((gradient ? p.style.isoCount : 0) << 10);
}

void LayerTextures::setUniforms(Program& prog, const RenderParams& params,
                                const std::vector<LayerTables>& tables, int firstUnit) const {
    const GLuint id = prog.id();
    constexpr int wn0 = kWeightTableSize;
    for (int i = 0; i < count(); ++i) {
        const Layer& l = layers_[static_cast<std::size_t>(i)];
        const VolumeLayer& p = params.layers[i];
        const VolumeStyle& st = p.style;
        const auto loc = [&](const char* name) { return prog.location(indexed(name, i).c_str()); };
        const int unit = firstUnit + kUnitsPerLayer * i;
        glProgramUniform1i(id, loc("layerVolume"), unit);
        glProgramUniform1i(id, loc("layerTable"), unit + 1);
        glProgramUniform1i(id, loc("layerGradient"), unit + 2);
        glProgramUniform1i(id, loc("layerAux"), unit + 3);
        glProgramUniform1i(id, loc("layerRate"), unit + 4);
        const double rs = (wn0 - 1) / (p.rateMax * wn0);
        glProgramUniform2f(id, loc("layerRateMap"), static_cast<float>(rs),
                           static_cast<float>(0.5 / wn0));
        glProgramUniform3fv(id, loc("layerTemporalColour"), 1, &p.temporalColour.x);
        constexpr int gn = GradientOpacity::kTableSize;
        const double gs = (gn - 1) / (std::max(double(st.gradientOpacityMax), 1e-30) * gn);
        glProgramUniform2f(id, loc("layerGoMap"), static_cast<float>(gs),
                           static_cast<float>(0.5 / gn));
        // Scalar tables as TransferFunction::lookup: ((v − min)/(max − min)·(N − 1) + ½)/N.
        constexpr int n = TransferFunction::kTableSize;
        const double scale = (n - 1) / ((p.tfRangeMax - p.tfRangeMin) * n);
        glProgramUniform2f(id, loc("layerMap"), static_cast<float>(scale),
                           static_cast<float>(0.5 / n - p.tfRangeMin * scale));
        glProgramUniform1i(id, loc("layerTableSize"),
                           static_cast<int>(tables[static_cast<std::size_t>(i)].table->size()));
        const bool gradient = layerNeedsGradient(p) && l.gradient;
        glProgramUniform1i(id, loc("layerWeightBy"), p.weightBy);
        constexpr int wn = kWeightTableSize;
        const double ws = (wn - 1) / ((p.weightMax - p.weightMin) * wn);
        glProgramUniform2f(id, loc("layerWeightMap"), static_cast<float>(ws),
                           static_cast<float>(0.5 / wn - p.weightMin * ws));
        glProgramUniform1f(id, loc("layerGradScale"), gradient ? l.gradient->scale() : 1.0f);
        glProgramUniform1f(id, loc("layerEpsilon"), p.gradientEpsilon);
        bindStyle(prog, st, i);
        for (int j = 0; gradient && j < st.isoCount; ++j) {
            glProgramUniform1f(id, prog.location(indexed("layerIsoValue", 4 * i + j).c_str()),
                               st.iso[j].value);
            glProgramUniform4fv(id, prog.location(indexed("layerIsoColour", 4 * i + j).c_str()), 1,
                                &st.iso[j].rgba.x);
        }
    }
}

}  // namespace kdswap::node
