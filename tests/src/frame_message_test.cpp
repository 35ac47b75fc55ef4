// The frame message's wire format: every field of the parameters (the style and the clipping
// included) and both tables survive encode → decode bit for bit; a quit message carries no
// tables; a render message without its tables, or with its bytes cut short, is refused.
#include "src/frame_message.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

#include "src/log.h"

namespace kdswap {
namespace {

// Every field set away from its default, so that a field the format dropped would show.
FrameMessage richMessage() {
    FrameMessage m;
    RenderParams& p = m.params;
    p.frame = 17;
    p.width = 321;
    p.height = 123;
    p.camera.position = {1.5, -2.25, 30.0};
    p.camera.focalPoint = {0.5, 0.25, -1.0};
    p.camera.viewUp = {0.0, 0.6, 0.8};
    p.camera.parallelProjection = true;
    p.camera.parallelScale = 7.5;
    p.camera.viewAngle = 42.0;
    p.sampleDistance = 0.375;
    p.opacityUnitDistance = 1.75;
    p.layers[0].tfRangeMin = -3.0;
    p.layers[0].tfRangeMax = 1200.0;
    p.withDepth = true;
    p.depthThreshold = 0.3f;
    p.method = RenderMethod::Slice;
    p.classification = Classification::Post;
    p.earlyTermination = 0.9f;
    p.emptySpaceSkipping = false;
    p.occlusionPass = false;
    p.preview = true;
    p.layers[0].gradientEpsilon = 0.0125f;
    VolumeStyle& s = p.layers[0].style;
    s.projection = Projection::Composite;
    s.shading = Shading::Gooch;
    s.lighting = {0.1f, 0.2f, 0.3f, 12.0f, false, {0.0f, 0.6f, 0.8f}};
    s.gooch = {{0.1f, 0.2f, 0.3f}, {0.4f, 0.5f, 0.6f}, 0.7f, 0.8f};
    s.silhouettes = {true, {0.9f, 0.8f, 0.7f}, 0.35f, 3.0f, 0.02f};
    s.depthCue = {true, {0.1f, 0.1f, 0.2f}, {0.3f, 0.3f, 0.4f}, 0.6f, 2.0f, 9.0f};
    s.gradientOpacity = true;
    s.gradientOpacityMax = 4.5f;
    s.isoCount = 3;
    for (int i = 0; i < kMaxIsosurfaces; ++i)
        s.iso[i] = {0.1f * (i + 1), glm::vec4(0.2f * i, 0.1f, 0.3f, 0.25f * (i + 1))};
    Clipping& c = p.clip;
    c.planeCount = 2;
    c.planes[0] = {{1.0, 2.0, 3.0}, {0.0, 0.0, -1.0}};
    c.planes[1] = {{-1.0, 0.5, 0.0}, {0.6, 0.8, 0.0}};
    c.box = true;
    c.boxWorld = {{-1.0, -2.0, -3.0}, {4.0, 5.0, 6.0}};
    c.capping = false;
    c.capGain = 1.6f;

    std::mt19937 rng(9);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    m.transferTable.resize(TransferFunction::kTableSize);
    for (glm::vec4& e : m.transferTable) e = {unit(rng), unit(rng), unit(rng), unit(rng)};
    m.gradientOpacity.max = 4.5;
    m.gradientOpacity.table.resize(GradientOpacity::kTableSize);
    for (float& v : m.gradientOpacity.table) v = unit(rng);
    return m;
}

TEST(FrameMessage, RoundTripKeepsEveryFieldAndTable) {
    const FrameMessage m = richMessage();
    const FrameMessage d = decodeFrame(encodeFrame(m));
    // RenderParams travels as its bytes: the decoded copy is the same object representation.
    // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): bytes sent and received, padding too
    EXPECT_EQ(std::memcmp(&d.params, &m.params, sizeof(RenderParams)), 0);
    // And field by field, for a readable failure.
    EXPECT_EQ(d.params.frame, 17);
    EXPECT_EQ(d.params.width, 321);
    EXPECT_EQ(d.params.camera.position, m.params.camera.position);
    EXPECT_EQ(d.params.camera.viewUp, m.params.camera.viewUp);
    EXPECT_TRUE(d.params.camera.parallelProjection);
    EXPECT_EQ(d.params.method, RenderMethod::Slice);
    EXPECT_EQ(d.params.classification, Classification::Post);
    EXPECT_FALSE(d.params.emptySpaceSkipping);
    EXPECT_FALSE(d.params.occlusionPass);
    EXPECT_TRUE(d.params.preview);
    EXPECT_EQ(d.params.layers[0].style.shading, Shading::Gooch);
    EXPECT_EQ(d.params.layers[0].style.lighting.direction,
              m.params.layers[0].style.lighting.direction);
    EXPECT_EQ(d.params.layers[0].style.gooch.warm, m.params.layers[0].style.gooch.warm);
    EXPECT_EQ(d.params.layers[0].style.silhouettes.colour,
              m.params.layers[0].style.silhouettes.colour);
    EXPECT_EQ(d.params.layers[0].style.depthCue.far, 9.0f);
    EXPECT_EQ(d.params.layers[0].style.isoCount, 3);
    for (int i = 0; i < kMaxIsosurfaces; ++i) {
        EXPECT_EQ(d.params.layers[0].style.iso[i].value, m.params.layers[0].style.iso[i].value);
        EXPECT_EQ(d.params.layers[0].style.iso[i].rgba, m.params.layers[0].style.iso[i].rgba);
    }
    EXPECT_EQ(d.params.clip.planeCount, 2);
    EXPECT_EQ(d.params.clip.planes[1].normal, m.params.clip.planes[1].normal);
    EXPECT_EQ(d.params.clip.boxWorld.hi, m.params.clip.boxWorld.hi);
    EXPECT_FALSE(d.params.clip.capping);
    EXPECT_EQ(d.params.clip.capGain, 1.6f);
    EXPECT_EQ(d.transferTable, m.transferTable);
    EXPECT_EQ(d.gradientOpacity.max, 4.5);
    EXPECT_EQ(d.gradientOpacity.table, m.gradientOpacity.table);
    // The transfer function the ranks rebuild from the message covers the range it was sent
    // with (node/layer_tables.h reads the table over layers[0]'s range).
    const TransferFunction tf(d.params.layers[0].tfRangeMin, d.params.layers[0].tfRangeMax,
                              d.transferTable);
    EXPECT_EQ(tf.rangeMin(), -3.0);
    EXPECT_EQ(tf.rangeMax(), 1200.0);
    EXPECT_EQ(tf.table(), m.transferTable);
}

TEST(FrameMessage, QuitAndAbortCarryNoTables) {
    for (FrameCommand command : {FrameCommand::Quit, FrameCommand::Abort}) {
        FrameMessage m;
        m.params.command = command;
        const std::vector<char> bytes = encodeFrame(m);
        const FrameMessage d = decodeFrame(bytes);
        EXPECT_EQ(d.params.command, command);
        EXPECT_TRUE(d.transferTable.empty());
        EXPECT_TRUE(d.gradientOpacity.table.empty());
        // Four records: params, the two tables (empty) and the gradient maximum.
        const std::size_t header = sizeof(std::uint32_t) + sizeof(std::uint64_t);
        EXPECT_EQ(bytes.size(), 4 * header + sizeof(RenderParams) + sizeof(double));
    }
}

TEST(FrameMessage, GradientTableTravelsOnlyWhenTheStyleUsesIt) {
    FrameMessage m = richMessage();
    m.params.layers[0].style.gradientOpacity = false;
    m.gradientOpacity = GradientOpacity{};
    const FrameMessage d = decodeFrame(encodeFrame(m));
    EXPECT_TRUE(d.gradientOpacity.table.empty());
    EXPECT_EQ(d.transferTable.size(), static_cast<std::size_t>(TransferFunction::kTableSize));
}

// The error a decode of `bytes` throws ("" when it decodes).
std::string decodeError(const std::vector<char>& bytes) {
    try {
        decodeFrame(bytes);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(FrameMessage, RefusesMalformedBytesWithAnError) {
    FrameMessage m = richMessage();
    m.transferTable.clear();
    EXPECT_NE(decodeError(encodeFrame(m)).find("wire: the frame's transfer table has 0 entries"),
              std::string::npos);
    m = richMessage();
    m.gradientOpacity.table.resize(10);
    EXPECT_NE(decodeError(encodeFrame(m)).find("gradient-opacity table has 10 entries"),
              std::string::npos);
    const std::vector<char> good = encodeFrame(richMessage());
    // Cut anywhere: never a read past the end.
    for (std::size_t n = 0; n < good.size(); n += 97) {
        const std::vector<char> cut(good.begin(), good.begin() + static_cast<long>(n));
        EXPECT_NE(decodeError(cut).find("wire: "), std::string::npos) << "cut at " << n;
    }
    std::vector<char> longer = good;
    longer.push_back('x');
    EXPECT_NE(decodeError(longer).find("bytes after the frame message's last record"),
              std::string::npos);
    // A record length that would wrap pos + size around (2^64 − 1) is refused.
    std::vector<char> wrap = good;
    const std::uint64_t huge = ~std::uint64_t(0);
    std::memcpy(wrap.data() + sizeof(std::uint32_t), &huge, sizeof huge);
    EXPECT_NE(decodeError(wrap).find("claims 18446744073709551615 bytes"), std::string::npos)
        << decodeError(wrap);
    std::vector<char> tag = good;
    tag[0] ^= 0x40;
    EXPECT_NE(decodeError(tag).find("was expected"), std::string::npos);
    EXPECT_EQ(decodeError(good), "");
}

}  // namespace
}  // namespace kdswap

namespace kdswap {
namespace {

// A fused frame: every volume's layer, table, weight and temporal table arrive as sent;
// tables that do not fit their layer are refused.
TEST(FrameMessage, FusedLayersAndTheirTablesRoundTrip) {
    FrameMessage m;
    m.transferTable.assign(TransferFunction::kTableSize, glm::vec4(0.5f));
    m.params.fused = true;
    m.params.volumeCount = 3;
    m.params.fusion = Fusion::Weight;
    m.params.timeStep[1] = 7;
    m.params.layers[1].label = true;
    m.params.layers[2].weightBy = 0;
    m.params.layers[2].temporal = true;
    m.params.layers[2].temporalColour = glm::vec3(0.1f, 0.2f, 0.3f);
    m.layerTables = {std::vector<glm::vec4>(TransferFunction::kTableSize, glm::vec4(0.25f)),
                     std::vector<glm::vec4>(117, glm::vec4(1.0f, 0.0f, 0.0f, 0.5f)),
                     std::vector<glm::vec4>(TransferFunction::kTableSize, glm::vec4(0.75f))};
    m.weightTables = {{}, {}, std::vector<float>(kWeightTableSize, 0.5f)};
    m.temporalTables = {{}, {}, std::vector<glm::vec2>(kWeightTableSize, glm::vec2(0.3f, 0.9f))};
    m.params.layers[0].style.gradientOpacity = true;
    m.gradientTables = {std::vector<float>(GradientOpacity::kTableSize, 0.2f), {}, {}};
    const FrameMessage d = decodeFrame(encodeFrame(m));
    // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): bytes sent and received, padding too
    EXPECT_EQ(std::memcmp(&d.params, &m.params, sizeof(RenderParams)), 0);
    EXPECT_EQ(d.params.timeStep[1], 7);
    EXPECT_EQ(d.layerTables, m.layerTables);
    EXPECT_EQ(d.weightTables, m.weightTables);
    EXPECT_EQ(d.temporalTables, m.temporalTables);
    EXPECT_EQ(d.gradientTables, m.gradientTables);

    FrameMessage bad = m;
    bad.layerTables[0].resize(10);  // a scalar table must have kTableSize entries
    EXPECT_THROW(decodeFrame(encodeFrame(bad)), Error);
    bad = m;
    bad.weightTables[2].clear();  // weighted without its table
    EXPECT_THROW(decodeFrame(encodeFrame(bad)), Error);
    bad = m;
    bad.temporalTables[2].resize(3);
    EXPECT_THROW(decodeFrame(encodeFrame(bad)), Error);
    bad = m;
    bad.gradientTables[0].clear();  // the style's gradient opacity without its table
    EXPECT_THROW(decodeFrame(encodeFrame(bad)), Error);
    bad = m;
    bad.params.layers[2].weightBy = 3;  // beyond the volumes
    EXPECT_THROW(decodeFrame(encodeFrame(bad)), Error);
}

// Frames after the first send only the tables that changed: an unchanged table is a record of
// its slot's number, taken by the receiver from the table it last received in that slot. The
// decoded frames equal the messages sent, frame after frame, whichever tables change.
TEST(FrameMessage, UnchangedTablesTravelAsTheirSlotAndDecodeAsBefore) {
    FrameMessage m = richMessage();
    m.params.fused = true;
    m.params.volumeCount = 2;
    m.params.layers[0].style.gradientOpacity = false;  // no layer uses its gradient table
    m.params.layers[1].label = true;
    m.layerTables = {std::vector<glm::vec4>(TransferFunction::kTableSize, glm::vec4(0.25f)),
                     std::vector<glm::vec4>(kMaxLabels, glm::vec4(1.0f, 0.0f, 0.0f, 0.5f))};
    m.weightTables = {{}, {}};
    m.temporalTables = {{}, {}};
    m.gradientTables = {{}, {}};
    TableCache sent, received;
    const std::vector<char> first = encodeFrame(m, &sent);
    const auto same = [](const FrameMessage& a, const FrameMessage& b) {
        // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): the params travel as bytes
        return std::memcmp(&a.params, &b.params, sizeof(RenderParams)) == 0 &&
               a.transferTable == b.transferTable &&
               a.gradientOpacity.table == b.gradientOpacity.table && a.layerTables == b.layerTables;
    };
    EXPECT_TRUE(same(decodeFrame(first, &received), m));
    // The same tables again: only the params and a few bytes a table.
    m.params.frame = 18;
    const std::vector<char> second = encodeFrame(m, &sent);
    std::printf("frame message: %zu bytes, then %zu with the same tables\n", first.size(),
                second.size());
    EXPECT_LT(second.size(), sizeof(RenderParams) + 200);
    EXPECT_GT(first.size(), 16 * std::size_t(kMaxLabels));
    EXPECT_TRUE(same(decodeFrame(second, &received), m));
    // One label's colour changes: that table travels whole, the rest stays a slot number.
    m.layerTables[1][5] = glm::vec4(0.0f, 1.0f, 0.0f, 1.0f);
    const std::vector<char> third = encodeFrame(m, &sent);
    EXPECT_GT(third.size(), 16 * std::size_t(kMaxLabels));
    EXPECT_LT(third.size(), first.size());
    EXPECT_TRUE(same(decodeFrame(third, &received), m));
    // Without the tables before, an unchanged record is an error, never a stale table.
    const auto error = [](const std::vector<char>& bytes, TableCache* cache) {
        try {
            decodeFrame(bytes, cache);
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    TableCache fresh;
    EXPECT_NE(error(third, &fresh).find("none came before"), std::string::npos);
    EXPECT_NE(error(third, nullptr).find("wire: record"), std::string::npos);
}

}  // namespace
}  // namespace kdswap
