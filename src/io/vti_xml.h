// The XML header of a VTK XML image data file (.vti), as far as its reader (vti_reader.cpp)
// needs it: the tags and their attributes, number lists, the array types. Internal to src/io/.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "src/volume.h"

namespace kdswap::detail::vti {

struct Tag {
    std::string name;  // "/Piece" for a closing tag
    std::map<std::string, std::string> attributes;
    bool selfClosing = false;
    std::size_t begin = 0, end = 0;  // '<' and one past '>'
};

// The tags of `text` from its start up to and including the first one named `stop`. Throws
// kdswap::Error naming `path`.
std::vector<Tag> scanTags(const std::string& path, const std::string& text, const char* stop);
// `count` numbers of the attribute `field` (its text `text`).
std::vector<double> numbers(const std::string& path, const std::string& field,
                            const std::string& text, std::size_t count);
// A DataArray type name ("Float32") as a scalar type; false when it is none kdswap reads.
bool vtiType(const std::string& name, ScalarType* type);
// A tag's attribute, which must be there; or `otherwise` when it is not.
const std::string& attribute(const std::string& path, const Tag& tag, const char* name);
std::string optional(const Tag& tag, const char* name, const std::string& otherwise);

}  // namespace kdswap::detail::vti
