// Label tables: the ITK-SNAP, FreeSurfer, names-only and JSON forms give the same entries they
// spell; the renderer's table puts each label's colour at its value, hides what is hidden, and
// gives labels a table misses their generated colour; generated colours are distinct.
#include "src/label_table.h"

#include <gtest/gtest.h>

#include <fstream>

#include "src/log.h"

namespace kdswap {
namespace {

std::string write(const std::string& name, const std::string& text) {
    std::string path = std::string(KDSWAP_TEST_TMP) + "/" + name;
    std::ofstream(path) << text;
    return path;
}

TEST(LabelTable, EveryFormatReadsWhatItSpells) {
    const LabelTable itk =
        readLabelTable(write("itk.txt",
                             "# ITK-SNAP Label Description File\n"
                             "    0     0    0    0        0  0  0    \"Clear Label\"\n"
                             "    3   255  128    0     0.75  1  1    \"Left hippocampus\"\n"
                             "    4     0    0  255        1  0  1    \"Hidden\"\n"),
                       100);
    ASSERT_EQ(itk.entries.size(), 3u);
    const LabelEntry* e = itk.find(3);
    ASSERT_NE(e, nullptr);
    EXPECT_EQ(e->name, "Left hippocampus");
    EXPECT_NEAR(e->colour.g, 128.0 / 255.0, 1e-6);
    EXPECT_FLOAT_EQ(e->opacity, 0.75f);
    EXPECT_FALSE(itk.find(4)->visible);

    const LabelTable fs = readLabelTable(
        write("fs.txt",
              "#No. Label Name: R G B A\n  2  Left-Cerebral-White-Matter  245 245 245  0\n"
              " 17  Left-Hippocampus  220 216 20 51\n"),
        100);
    EXPECT_EQ(fs.find(2)->name, "Left-Cerebral-White-Matter");
    EXPECT_NEAR(fs.find(17)->opacity, 1.0 - 51.0 / 255.0, 1e-6);

    const LabelTable names =
        readLabelTable(write("aal.txt", "1 Precentral_L 2001\n2 Precentral_R 2002\n"), 100);
    EXPECT_TRUE(names.find(2)->generatedColour);
    EXPECT_EQ(names.find(2)->colour, generatedLabelColour(2));

    const LabelTable json = readLabelTable(
        write("l.json", R"({"labels": [{"value": 5, "name": "five", "color": [0, 0.5, 1],
                             "opacity": 0.25, "visible": false}]})"),
        100);
    EXPECT_EQ(json.find(5)->colour, glm::vec3(0.0f, 0.5f, 1.0f));
    EXPECT_FALSE(json.find(5)->visible);
    EXPECT_THROW(readLabelTable(write("big.txt", "101 x 1 2 3 0\n"), 100), Error);
    EXPECT_THROW(readLabelTable(write("quote.txt", "1 0 0 0 1 1 1 \"open\n"), 100), Error);
}

TEST(LabelTable, TheRenderersTablePutsEachLabelAtItsValue) {
    LabelTable t;
    t.entries.push_back({3, "three", glm::vec3(1, 0, 0), 0.5f, true, false});
    t.entries.push_back({4, "four", glm::vec3(0, 1, 0), 1.0f, false, false});
    const std::vector<glm::vec4> rgba = labelRgba(t, 8, {6}, 0.5);
    ASSERT_EQ(rgba.size(), 8u);
    EXPECT_EQ(rgba[0].a, 0.0f);                              // background
    EXPECT_EQ(rgba[3], glm::vec4(1, 0, 0, 0.25f));           // opacity × scale
    EXPECT_EQ(rgba[4].a, 0.0f);                              // not visible
    EXPECT_EQ(rgba[6].a, 0.0f);                              // hidden
    EXPECT_EQ(glm::vec3(rgba[5]), generatedLabelColour(5));  // missed: generated
    EXPECT_EQ(rgba[5].a, 0.5f);
    // Generated colours: neighbouring labels far apart, all in [0, 1].
    for (int v = 1; v < 200; ++v) {
        const glm::vec3 a = generatedLabelColour(v), b = generatedLabelColour(v + 1);
        EXPECT_GT(glm::length(a - b), 0.1f) << v;
        EXPECT_TRUE(glm::all(glm::greaterThanEqual(a, glm::vec3(0))) &&
                    glm::all(glm::lessThanEqual(a, glm::vec3(1))));
    }
}

}  // namespace
}  // namespace kdswap
