// Rank-tagged log lines on stderr (errors, warnings) and stdout (info, unless stdout carries
// control replies).
#include "src/log.h"

#include <atomic>
#include <cstdio>
#include <cstdlib>

namespace kdswap {
namespace {
int gRank = 0;
bool gPrintInfo = true;
std::atomic<bool> gInfoToStderr{false};

void emit(std::FILE* stream, const char* level, const std::string& message) {
    std::fprintf(stream, "kdswap[%d] %s: %s\n", gRank, level, message.c_str());
    std::fflush(stream);
}
}  // namespace

void setLogRank(int rank, bool printInfo) {
    gRank = rank;
    gPrintInfo = printInfo;
}

int logRank() { return gRank; }

void logInfo(const std::string& message) {
    if (gPrintInfo) emit(gInfoToStderr ? stderr : stdout, "info", message);
}

void setInfoToStderr(bool toStderr) { gInfoToStderr = toStderr; }

void logWarning(const std::string& message) { emit(stderr, "warning", message); }

void logError(const std::string& message) { emit(stderr, "error", message); }

void checkFailed(const char* file, int line, const std::string& what) {
    logError(fmt(file, ":", line, ": ", what, " failed"));
    std::abort();
}

}  // namespace kdswap
