// Label maps' categorical colour tables (atlases: aal, brodmann, NeuroMaps). A table gives each
// label value a colour, an opacity and a visibility; it is read from
//   - an ITK-SNAP label description: "IDX R G B A VIS MSH \"NAME\"" (colours 0–255, A in [0,1]),
//   - a FreeSurfer colour LUT: "IDX NAME R G B A" (colours 0–255, A transparency 0–255), or names
//     only, "IDX NAME [CODE]" (MRIcron's atlas .txt files), which take generated colours,
//   - JSON: {"labels": [{"value": 1, "name": "…", "color": [r, g, b], "opacity": 1,
//     "visible": true}, …]} (colours 0–1),
// or generated: distinct hues by the golden angle, for every label. Label 0 is background
// (transparent) unless a table gives it a colour.
#pragma once

#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace kdswap {

struct LabelEntry {
    int value = 0;
    std::string name;
    glm::vec3 colour{1.0f};
    float opacity = 1.0f;
    bool visible = true;
    bool generatedColour = false;  // the table named the label but gave no colour
};

struct LabelTable {
    std::vector<LabelEntry> entries;
    const LabelEntry* find(int value) const;
};

// Throws kdswap::Error naming the file and line (or field) for anything malformed: a value
// outside 0 … maxLabel, colours out of range, a label listed twice.
LabelTable readLabelTable(const std::string& path, int maxLabel);

// The colour generated for `label` (≥ 1): hue label·137.5°, saturation 0.65, value 0.95.
glm::vec3 generatedLabelColour(int label);

// The renderer's table: entry v (0 … size − 1) is label v's straight RGBA — its table colour,
// its opacity times `opacityScale`, 0 where hidden (`hide`, or not visible in the table); a
// label the table misses gets its generated colour; label 0 is transparent unless the table
// lists it.
std::vector<glm::vec4> labelRgba(const LabelTable& table, int size, const std::vector<int>& hide,
                                 double opacityScale);

}  // namespace kdswap
