// Label tables (see label_table.h).
#include "src/label_table.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "src/json_document.h"
#include "src/json_fields.h"
#include "src/log.h"
#include "src/parse.h"

namespace kdswap {
namespace {

bool isNumber(const std::string& w, double* v) { return parseDouble(w, v) && std::isfinite(*v); }

int labelValue(double v, int maxLabel, const std::string& where) {
    if (v != std::floor(v) || v < 0 || v > maxLabel)
        throw Error(fmt(where, ": label value ", v, ": expected an integer from 0 to ", maxLabel));
    return static_cast<int>(v);
}

float channel255(double v, const std::string& where) {
    if (!(v >= 0 && v <= 255)) throw Error(fmt(where, ": colour ", v, ": expected 0 to 255"));
    return static_cast<float>(v / 255.0);
}

void add(LabelTable& t, LabelEntry e, const std::string& where) {
    if (t.find(e.value)) throw Error(fmt(where, ": label ", e.value, " is listed twice"));
    t.entries.push_back(std::move(e));
}

LabelTable readJsonTable(const std::string& text, const std::string& path, int maxLabel) {
    const nlohmann::json j = parseJsonDocument(text, path);
    if (!j.is_object() || !j.contains("labels") || !j["labels"].is_array())
        throw Error(
            fmt(path, ": expected {\"labels\": [{\"value\": …, \"color\": [r, g, b]}, …]}"));
    LabelTable t;
    std::size_t i = 0;
    for (const nlohmann::json& l : j["labels"]) {
        const std::string where = fmt(path, ": labels[", i++, "]");
        if (!l.is_object() || !l.contains("value") || !l["value"].is_number())
            throw Error(fmt(where, ": expected an object with a numeric 'value'"));
        for (const auto& [key, unused] : l.items())
            if (key != "value" && key != "name" && key != "color" && key != "opacity" &&
                key != "visible")
                throw Error(fmt(where, ": unknown field '", key,
                                "' (expected value, name, color, opacity, visible)"));
        LabelEntry e;
        e.value = labelValue(l["value"].get<double>(), maxLabel, where);
        if (l.contains("name")) {
            if (!l["name"].is_string()) throw Error(fmt(where, ".name: expected a string"));
            e.name = l["name"].get<std::string>();
        }
        if (l.contains("color")) {
            const nlohmann::json& c = l["color"];
            if (!c.is_array() || c.size() != 3)
                throw Error(fmt(where, ".color: expected [r, g, b] in [0, 1]"));
            for (int k = 0; k < 3; ++k) {
                if (!c[k].is_number() || !(c[k].get<double>() >= 0 && c[k].get<double>() <= 1))
                    throw Error(fmt(where, ".color: expected [r, g, b] in [0, 1]"));
                e.colour[k] = c[k].get<float>();
            }
        } else {
            e.colour = generatedLabelColour(e.value);
            e.generatedColour = true;
        }
        if (l.contains("opacity")) {
            if (!l["opacity"].is_number() ||
                !(l["opacity"].get<double>() >= 0 && l["opacity"].get<double>() <= 1))
                throw Error(fmt(where, ".opacity: expected a number in [0, 1]"));
            e.opacity = l["opacity"].get<float>();
        }
        if (l.contains("visible")) {
            if (!l["visible"].is_boolean())
                throw Error(fmt(where, ".visible: expected true/false"));
            e.visible = l["visible"].get<bool>();
        }
        add(t, e, where);
    }
    return t;
}

LabelTable readTextTable(std::istream& in, const std::string& path, int maxLabel) {
    LabelTable t;
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
        const std::string where = fmt(path, ": line ", n);
        const std::size_t hash = line.find('#');
        if (hash != std::string::npos) line.erase(hash);
        // A quoted name (ITK-SNAP) is one word.
        std::vector<std::string> w;
        std::istringstream words(line);
        std::string word;
        while (words >> word) {
            if (word[0] == '"') {
                std::string rest;
                while (word.back() != '"' || word.size() == 1) {
                    if (!(words >> rest)) throw Error(fmt(where, ": unterminated quoted name"));
                    word += " " + rest;
                }
                word = word.substr(1, word.size() - 2);
            }
            w.push_back(word);
        }
        if (w.empty()) continue;
        double v[8];
        if (!isNumber(w[0], &v[0]))
            throw Error(fmt(where, ": '", w[0], "': expected a label value first"));
        LabelEntry e;
        e.value = labelValue(v[0], maxLabel, where);
        if (w.size() >= 2 && isNumber(w[1], &v[1])) {
            // ITK-SNAP: IDX R G B A VIS MSH "NAME".
            if (w.size() < 7)
                throw Error(fmt(where, ": expected IDX R G B A VIS MSH \"NAME\" (ITK-SNAP)"));
            for (int k = 2; k < 7; ++k)
                if (!isNumber(w[static_cast<std::size_t>(k)], &v[k]))
                    throw Error(
                        fmt(where, ": '", w[static_cast<std::size_t>(k)], "': expected a number"));
            for (int k = 0; k < 3; ++k) e.colour[k] = channel255(v[1 + k], where);
            if (!(v[4] >= 0 && v[4] <= 1))
                throw Error(fmt(where, ": alpha ", v[4], ": expected 0 to 1"));
            e.opacity = static_cast<float>(v[4]);
            e.visible = v[5] != 0;
            if (w.size() > 7) e.name = w[7];
        } else {
            // FreeSurfer: IDX NAME R G B A (A: transparency), or names only: IDX NAME [CODE].
            if (w.size() < 2) throw Error(fmt(where, ": expected IDX NAME [R G B A]"));
            e.name = w[1];
            if (w.size() >= 6) {
                for (int k = 2; k < 6; ++k)
                    if (!isNumber(w[static_cast<std::size_t>(k)], &v[k]))
                        throw Error(fmt(where, ": '", w[static_cast<std::size_t>(k)],
                                        "': expected a number (FreeSurfer: IDX NAME R G B A)"));
                for (int k = 0; k < 3; ++k) e.colour[k] = channel255(v[2 + k], where);
                e.opacity = 1.0f - channel255(v[5], where);
            } else {
                e.colour = generatedLabelColour(e.value);
                e.generatedColour = true;
            }
        }
        add(t, e, where);
    }
    return t;
}

}  // namespace

const LabelEntry* LabelTable::find(int value) const {
    for (const LabelEntry& e : entries)
        if (e.value == value) return &e;
    return nullptr;
}

glm::vec3 generatedLabelColour(int label) {
    const double h = std::fmod(label * 137.50776405, 360.0) / 60.0, s = 0.65, v = 0.95;
    const double c = v * s, x = c * (1 - std::fabs(std::fmod(h, 2.0) - 1)), m = v - c;
    glm::dvec3 rgb;
    switch (static_cast<int>(h)) {
        case 0:
            rgb = {c, x, 0};
            break;
        case 1:
            rgb = {x, c, 0};
            break;
        case 2:
            rgb = {0, c, x};
            break;
        case 3:
            rgb = {0, x, c};
            break;
        case 4:
            rgb = {x, 0, c};
            break;
        default:
            rgb = {c, 0, x};
            break;
    }
    return glm::vec3(rgb + m);
}

LabelTable readLabelTable(const std::string& path, int maxLabel) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(fmt(path, ": cannot open label table"));
    std::ostringstream text;
    text << in.rdbuf();
    const std::string s = text.str();
    const std::size_t first = s.find_first_not_of(" \t\r\n");
    if (first != std::string::npos && s[first] == '{') return readJsonTable(s, path, maxLabel);
    std::istringstream lines(s);
    return readTextTable(lines, path, maxLabel);
}

std::vector<glm::vec4> labelRgba(const LabelTable& table, int size, const std::vector<int>& hide,
                                 double opacityScale) {
    std::vector<glm::vec4> rgba(static_cast<std::size_t>(size), glm::vec4(0.0f));
    for (int v = 1; v < size; ++v)
        rgba[static_cast<std::size_t>(v)] = glm::vec4(generatedLabelColour(v), 1.0f);
    for (const LabelEntry& e : table.entries)
        if (e.value < size)
            rgba[static_cast<std::size_t>(e.value)] =
                glm::vec4(e.colour, e.visible ? e.opacity : 0.0f);
    for (glm::vec4& c : rgba) c.a = static_cast<float>(c.a * opacityScale);
    for (int h : hide)
        if (h >= 0 && h < size) rgba[static_cast<std::size_t>(h)].a = 0.0f;
    return rgba;
}

}  // namespace kdswap
