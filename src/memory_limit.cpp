// Memory limits per rank (see memory_limit.h).
#include "src/memory_limit.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "src/log.h"

namespace kdswap {

long long physicalMemoryBytes() {
    const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
    return pages > 0 && page > 0 ? static_cast<long long>(pages) * page : 0;
}

int ranksOnThisNode() {
    for (const char* name : {"OMPI_COMM_WORLD_LOCAL_SIZE", "MPI_LOCALNRANKS"})
        if (const char* v = std::getenv(name)) {
            const int n = std::atoi(v);
            if (n > 0) return n;
        }
    return 1;
}

long long defaultMemoryLimit(int ranksOnNode) {
    constexpr long long kGiB = 1LL << 30;
    const long long physical = physicalMemoryBytes();
    if (physical <= 0) return 16 * kGiB;
    return std::max(kGiB, physical / 4 * 3 / std::max(1, ranksOnNode));
}

long long parseByteSize(const std::string& text, const std::string& what) {
    const auto bad = [&] {
        return Error(fmt(what, " '", text, "': expected a size such as 4G, 512M or 1048576"));
    };
    if (text.empty()) throw bad();
    std::size_t end = 0;
    double value = 0.0;
    try {
        value = std::stod(text, &end);
    } catch (...) {
        throw bad();
    }
    double unit = 1.0;
    if (end < text.size()) {
        const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(text[end])));
        const std::string rest = text.substr(end + 1);
        if (rest != "" && rest != "B" && rest != "iB" && rest != "b") throw bad();
        switch (c) {
            case 'K':
                unit = 1024.0;
                break;
            case 'M':
                unit = 1024.0 * 1024;
                break;
            case 'G':
                unit = 1024.0 * 1024 * 1024;
                break;
            case 'T':
                unit = 1024.0 * 1024 * 1024 * 1024;
                break;
            default:
                throw bad();
        }
    }
    const double bytes = value * unit;
    if (!(bytes >= 1.0) || !(bytes < 9.0e18)) throw bad();
    return static_cast<long long>(bytes);
}

std::string formatBytes(long long bytes) {
    char buf[64];
    const double b = static_cast<double>(bytes);
    if (b >= 1024.0 * 1024 * 1024)
        std::snprintf(buf, sizeof buf, "%.2f GiB", b / (1024.0 * 1024 * 1024));
    else if (b >= 1024.0 * 1024)
        std::snprintf(buf, sizeof buf, "%.1f MiB", b / (1024.0 * 1024));
    else
        std::snprintf(buf, sizeof buf, "%lld bytes", bytes);
    return buf;
}

void checkMemory(long long bytes, long long limit, const std::string& what,
                 const std::string& purpose) {
    if (bytes > limit)
        throw Error(fmt(what, ": needs ", formatBytes(bytes), " for ", purpose,
                        ", more than the limit of ", formatBytes(limit),
                        " per rank (--max-memory)"));
}

}  // namespace kdswap
