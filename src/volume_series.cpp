// Time series of volumes (see volume_series.h).
#include "src/volume_series.h"

#include <sys/stat.h>

#include <cstdio>

#include "src/flow/derived_fields.h"
#include "src/log.h"

namespace kdswap {
namespace {

bool exists(const std::string& path) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0;
}

// The pattern with step n: the one integer conversion replaced.
std::string stepPath(const std::string& pattern, int n) {
    char buffer[4096];
    const int len = std::snprintf(buffer, sizeof buffer, pattern.c_str(), n);
    if (len < 0 || len >= static_cast<int>(sizeof buffer))
        throw Error(fmt(pattern, ": series pattern too long"));
    return buffer;
}

// Exactly one conversion %[0][width]d, and no other '%' but "%%".
void checkPattern(const std::string& pattern) {
    int conversions = 0;
    for (std::size_t i = 0; i < pattern.size(); ++i) {
        if (pattern[i] != '%') continue;
        if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
            ++i;
            continue;
        }
        std::size_t j = i + 1;
        while (j < pattern.size() && pattern[j] >= '0' && pattern[j] <= '9') ++j;
        if (j >= pattern.size() || pattern[j] != 'd' || j - i > 4)
            throw Error(fmt(pattern,
                            ": a series pattern takes one integer conversion such as "
                            "%d or %03d"));
        ++conversions;
        i = j;
    }
    if (conversions != 1)
        throw Error(fmt(pattern,
                        ": a series pattern takes exactly one integer conversion (%d, "
                        "%03d), found ",
                        conversions));
}

}  // namespace

bool isSeriesPattern(const std::string& path) { return path.find('%') != std::string::npos; }

std::vector<std::string> expandSeriesPattern(const std::string& pattern) {
    checkPattern(pattern);
    const int first = exists(stepPath(pattern, 0)) ? 0 : 1;
    std::vector<std::string> paths;
    for (int n = first; n < first + 100000 && exists(stepPath(pattern, n)); ++n)
        paths.push_back(stepPath(pattern, n));
    if (paths.empty())
        throw Error(fmt(pattern, ": the series pattern matches no file (tried ",
                        stepPath(pattern, 0), " and ", stepPath(pattern, 1), ")"));
    return paths;
}

VolumeSeries::VolumeSeries(std::vector<std::string> paths, const RawLayout* raw,
                           const std::string& derive)
    : paths_(std::move(paths)) {
    KDSWAP_CHECK(!paths_.empty());
    if (raw) hasRaw_ = true, raw_ = *raw;
    derive_ = derive;
    sources_.resize(paths_.size());
    info_ = source(0).info();
    if (paths_.size() > 1 && info_.steps > 1)
        throw Error(fmt(paths_[0], ": a 4D file (", info_.steps,
                        " steps) in a series of files: expected 3D steps"));
    steps_ = paths_.size() > 1 ? static_cast<int>(paths_.size()) : info_.steps;
}

VolumeSource& VolumeSeries::source(int file) {
    auto& s = sources_[static_cast<std::size_t>(file)];
    if (!s) {
        s = openScalarVolume(paths_[static_cast<std::size_t>(file)], hasRaw_ ? &raw_ : nullptr,
                             derive_);
        if (file > 0) {
            const VolumeInfo& i = s->info();
            if (i.dims != info_.dims || i.steps != 1)
                throw Error(fmt(i.path, ": step ", file, " has dims ", i.dims.x, "x", i.dims.y, "x",
                                i.dims.z, (i.steps != 1 ? " and a fourth dimension" : ""),
                                ", the first step (", info_.path, ") ", info_.dims.x, "x",
                                info_.dims.y, "x", info_.dims.z, ": expected the same"));
            if (i.origin != info_.origin || i.spacing != info_.spacing ||
                i.direction != info_.direction)
                throw Error(fmt(i.path, ": step ", file, " is placed differently from the first (",
                                info_.path, "): expected the same origin, spacing and axes"));
        }
    }
    return *s;
}

VolumeRegion VolumeSeries::read(const Box3i& box, int step) {
    KDSWAP_CHECK(step >= 0 && step < steps_);
    if (paths_.size() == 1) return source(0).readStep(box, step);
    return source(step).read(box);
}

void VolumeSeries::checkEveryStep() {
    for (std::size_t i = 1; i < paths_.size(); ++i) source(static_cast<int>(i));
}

long long VolumeSeries::bufferBytes() const { return sources_[0] ? sources_[0]->bufferBytes() : 0; }

bool VolumeSeries::sequential() const { return sources_[0] && sources_[0]->sequential(); }

}  // namespace kdswap
