// Helpers shared by the fuzz targets (tests/fuzz): the input as a file of the right name in a
// per-process folder, because the readers take paths. Every target catches kdswap::Error (a
// clean refusal); anything else that escapes — another exception, a crash, a sanitizer report,
// an abort — is a finding.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace kdswap::fuzz {

// The scratch folder's path in static storage that outlives every destructor (the exit
// handler below runs after the std::string's destruction).
inline char* scratchPath() {
    static char path[4096];
    return path;
}

// A folder of this process's own under $TMPDIR, made once and removed at exit.
inline const std::string& scratchDir() {
    static const std::string dir = [] {
        const char* tmp = std::getenv("TMPDIR");
        std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/kdswap-fuzz-XXXXXX";
        if (pattern.size() >= 4096 || !::mkdtemp(&pattern[0])) std::abort();
        std::snprintf(scratchPath(), 4096, "%s", pattern.c_str());
        std::atexit([] {
            std::error_code ignored;
            std::filesystem::remove_all(scratchPath(), ignored);
        });
        return pattern;
    }();
    return dir;
}

// Writes `size` bytes to scratchDir()/name and returns the path.
inline std::string writeInput(const std::string& name, const std::uint8_t* data, std::size_t size) {
    const std::string path = scratchDir() + "/" + name;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) std::abort();
    if (size && std::fwrite(data, 1, size, f) != size) std::abort();
    std::fclose(f);
    return path;
}

}  // namespace kdswap::fuzz
