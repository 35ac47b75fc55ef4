// Logging and checks shared by every module. Log lines carry the rank (`kdswap[3] error: ...`);
// by default only rank 0 prints info lines, while warnings and errors print from any rank.
// Bad user input is reported by throwing kdswap::Error with one line that names the file or
// flag, the field and what was expected; invariants use KDSWAP_CHECK, which prints both sides.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace kdswap {

// An error caused by the user's input (a file, a flag, a scene field). what() is one line.
class Error : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// Sets the rank shown in log lines and whether info lines print on this rank.
void setLogRank(int rank, bool printInfo);
int logRank();

void logInfo(const std::string& message);
// Info lines go to stderr instead of stdout (while stdout carries control replies).
void setInfoToStderr(bool toStderr);
void logWarning(const std::string& message);
void logError(const std::string& message);

// Builds a message from streamable parts: fmt("dims ", x, " must be positive").
template <typename... Args>
std::string fmt(const Args&... args) {
    std::ostringstream out;
    (out << ... << args);
    return out.str();
}

[[noreturn]] void checkFailed(const char* file, int line, const std::string& what);

}  // namespace kdswap

#define KDSWAP_CHECK(cond)                                                      \
    do {                                                                        \
        if (!(cond)) ::kdswap::checkFailed(__FILE__, __LINE__, "check " #cond); \
    } while (0)

#define KDSWAP_CHECK_OP(a, op, b)                                                                 \
    do {                                                                                          \
        const auto& kdswapA_ = (a);                                                               \
        const auto& kdswapB_ = (b);                                                               \
        if (!(kdswapA_ op kdswapB_))                                                              \
            ::kdswap::checkFailed(                                                                \
                __FILE__, __LINE__,                                                               \
                ::kdswap::fmt("check " #a " " #op " " #b " (", kdswapA_, " vs ", kdswapB_, ")")); \
    } while (0)

#define KDSWAP_CHECK_EQ(a, b) KDSWAP_CHECK_OP(a, ==, b)
#define KDSWAP_CHECK_NE(a, b) KDSWAP_CHECK_OP(a, !=, b)
#define KDSWAP_CHECK_LT(a, b) KDSWAP_CHECK_OP(a, <, b)
#define KDSWAP_CHECK_LE(a, b) KDSWAP_CHECK_OP(a, <=, b)
#define KDSWAP_CHECK_GE(a, b) KDSWAP_CHECK_OP(a, >=, b)
