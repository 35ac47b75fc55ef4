// The text helpers of the header readers (see volume_io_detail.h).
#include <sstream>

#include "src/io/volume_io_detail.h"

namespace kdswap::detail {

bool endsWith(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() &&
           s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::vector<std::string> headerWords(const std::string& s) {
    std::istringstream in(s);
    std::vector<std::string> out;
    for (std::string w; in >> w;) out.push_back(w);
    return out;
}

bool typeOfName(const std::map<std::string, ScalarType>& names, const std::string& name,
                ScalarType* type) {
    const auto it = names.find(name);
    if (it == names.end()) return false;
    *type = it->second;
    return true;
}

}  // namespace kdswap::detail
