// The .vti reader's XML header (see vti_xml.h).
#include "src/io/vti_xml.h"

#include <cctype>
#include <cmath>

#include "src/io/volume_io_detail.h"
#include "src/log.h"

namespace kdswap::detail::vti {

// The tags of `text` from `from` up to and including the first one named `stop`.
std::vector<Tag> scanTags(const std::string& path, const std::string& text, const char* stop) {
    std::vector<Tag> tags;
    std::size_t at = 0;
    for (;;) {
        at = text.find('<', at);
        if (at == std::string::npos) return tags;
        if (text.compare(at, 4, "<!--") == 0) {
            const std::size_t close = text.find("-->", at);
            if (close == std::string::npos) throw Error(fmt(path, ": unterminated XML comment"));
            at = close + 3;
            continue;
        }
        if (text.compare(at, 2, "<?") == 0) {
            const std::size_t close = text.find("?>", at);
            if (close == std::string::npos) throw Error(fmt(path, ": unterminated '<?'"));
            at = close + 2;
            continue;
        }
        Tag tag;
        tag.begin = at;
        std::size_t i = at + 1;
        const auto nameEnd = [&](std::size_t j) {
            while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j])) &&
                   text[j] != '>' && text[j] != '/')
                ++j;
            return j;
        };
        if (i < text.size() && text[i] == '/') ++i;
        std::size_t j = nameEnd(i);
        tag.name = text.substr(at + 1, j - at - 1);
        if (tag.name.empty() || tag.name == "/")
            throw Error(fmt(path, ": malformed XML at byte ", at));
        for (i = j;;) {
            while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
            if (i >= text.size()) throw Error(fmt(path, ": truncated XML tag <", tag.name, ">"));
            if (text[i] == '>') break;
            if (text[i] == '/' && i + 1 < text.size() && text[i + 1] == '>') {
                tag.selfClosing = true;
                ++i;
                break;
            }
            j = i;
            while (j < text.size() && text[j] != '=' && text[j] != '>' &&
                   !std::isspace(static_cast<unsigned char>(text[j])))
                ++j;
            const std::string key = text.substr(i, j - i);
            if (key.empty() || j + 1 >= text.size() || text[j] != '=' ||
                (text[j + 1] != '"' && text[j + 1] != '\''))
                throw Error(fmt(path, ": malformed XML attribute in <", tag.name, "> at byte ", i));
            const std::size_t close = text.find(text[j + 1], j + 2);
            if (close == std::string::npos)
                throw Error(fmt(path, ": truncated XML attribute '", key, "' in <", tag.name, ">"));
            tag.attributes[key] = text.substr(j + 2, close - j - 2);
            i = close + 1;
        }
        tag.end = i + 1;
        at = tag.end;
        tags.push_back(tag);
        if (tag.name == stop) return tags;
    }
}

std::vector<double> numbers(const std::string& path, const std::string& field,
                            const std::string& text, std::size_t count) {
    std::istringstream in(text);
    std::vector<double> out;
    for (std::string w; in >> w;) {
        double v = 0.0;
        if (!parseDouble(w, &v) || !std::isfinite(v))
            throw Error(fmt(path, ": ", field, " '", text, "': '", w, "' is not a finite number"));
        out.push_back(v);
    }
    if (out.size() != count)
        throw Error(fmt(path, ": ", field, " '", text, "': expected ", count, " numbers"));
    return out;
}

bool vtiType(const std::string& name, ScalarType* type) {
    static const std::map<std::string, ScalarType> names = {
        {"Int8", ScalarType::I8},     {"UInt8", ScalarType::U8},   {"Int16", ScalarType::I16},
        {"UInt16", ScalarType::U16},  {"Int32", ScalarType::I32},  {"UInt32", ScalarType::U32},
        {"Float32", ScalarType::F32}, {"Float64", ScalarType::F64}};
    const auto it = names.find(name);
    if (it == names.end()) return false;
    *type = it->second;
    return true;
}

const std::string& attribute(const std::string& path, const Tag& tag, const char* name) {
    const auto it = tag.attributes.find(name);
    if (it == tag.attributes.end())
        throw Error(fmt(path, ": <", tag.name, "> has no '", name, "' attribute"));
    return it->second;
}

std::string optional(const Tag& tag, const char* name, const std::string& otherwise) {
    const auto it = tag.attributes.find(name);
    return it == tag.attributes.end() ? otherwise : it->second;
}

}  // namespace kdswap::detail::vti
