// Injected faults (see fault_injection.h).
#include "src/fault_injection.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "src/frame_times.h"
#include "src/log.h"

namespace kdswap {
namespace {

// FRAME "*": every frame.
constexpr int kEveryFrame = -2;

struct Fault {
    bool armed = false;
    int rank = -1, phase = -1, frame = -1;
    std::string action;
    std::size_t leakBytes = 4096;  // "leak": 4 KiB; "leakN": N bytes
};

// KDSWAP_FAULT, read once; a malformed value is a test's mistake: said on stderr, not armed.
const Fault& fault() {
    static const Fault f = [] {
        Fault parsed;
        const char* text = std::getenv("KDSWAP_FAULT");
        if (!text || !*text) return parsed;
        char phase[32] = {0}, frame[16] = {0}, action[32] = {0}, bytes[16] = {0};
        if (std::sscanf(text, "%d:%31[a-z]:%15[0-9*]:%31[a-z]%15[0-9]", &parsed.rank, phase, frame,
                        action, bytes) < 4) {
            std::fprintf(stderr, "KDSWAP_FAULT '%s': expected RANK:PHASE:FRAME:ACTION\n", text);
            return parsed;
        }
        for (int p = 0; p < kPhaseCount; ++p)
            if (std::strcmp(phase, phaseName(p)) == 0) parsed.phase = p;
        if (std::strcmp(phase, "load") == 0) parsed.phase = kLoadFault;
        parsed.frame = std::strcmp(frame, "*") == 0 ? kEveryFrame : std::atoi(frame);
        parsed.action = action;
        if (bytes[0] != '\0') {
            if (parsed.action != "leak") parsed.action += bytes;  // unknown: refused below
            parsed.leakBytes = std::strtoull(bytes, nullptr, 10);
        }
        parsed.armed = parsed.phase >= 0 && (parsed.action == "fail" || parsed.action == "stall" ||
                                             parsed.action == "exit" || parsed.action == "leak");
        if (!parsed.armed)
            std::fprintf(stderr, "KDSWAP_FAULT '%s': unknown phase or action\n", text);
        return parsed;
    }();
    return f;
}

}  // namespace

std::string faultPoint(int rank, int phase, int frame) {
    const Fault& f = fault();
    if (!f.armed || rank != f.rank || phase != f.phase ||
        (f.frame != kEveryFrame && frame != f.frame))
        return {};
    if (f.action == "exit") std::_Exit(3);
    if (f.action == "leak") {
        // Stored, so not optimised away; then dropped. Written, so that the pages count in the
        // process's resident memory (the soaks' leak check reads VmRSS).
        char* volatile lost = static_cast<char*>(std::malloc(f.leakBytes));
        if (lost) std::memset(lost, 1, f.leakBytes);
        static_cast<void>(lost);
        return {};
    }
    if (f.action == "stall")
        for (;;) pause();  // until a signal ends the process
    if (phase == kLoadFault)
        return fmt("injected fault: rank ", rank, " failed at its brick load (KDSWAP_FAULT)");
    return fmt("injected fault: rank ", rank, " failed at ", phaseName(phase), " of frame ", frame,
               " (KDSWAP_FAULT)");
}

}  // namespace kdswap
