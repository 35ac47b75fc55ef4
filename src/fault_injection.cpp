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

struct Fault {
    bool armed = false;
    int rank = -1, phase = -1, frame = -1;
    std::string action;
};

// KDSWAP_FAULT, read once; a malformed value is a test's mistake: said on stderr, not armed.
const Fault& fault() {
    static const Fault f = [] {
        Fault parsed;
        const char* text = std::getenv("KDSWAP_FAULT");
        if (!text || !*text) return parsed;
        char phase[32] = {0}, action[32] = {0};
        if (std::sscanf(text, "%d:%31[a-z]:%d:%31[a-z]", &parsed.rank, phase, &parsed.frame,
                        action) != 4) {
            std::fprintf(stderr, "KDSWAP_FAULT '%s': expected RANK:PHASE:FRAME:ACTION\n", text);
            return parsed;
        }
        for (int p = 0; p < kPhaseCount; ++p)
            if (std::strcmp(phase, phaseName(p)) == 0) parsed.phase = p;
        if (std::strcmp(phase, "load") == 0) parsed.phase = kLoadFault;
        parsed.action = action;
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
    if (!f.armed || rank != f.rank || phase != f.phase || frame != f.frame) return {};
    if (f.action == "exit") std::_Exit(3);
    if (f.action == "leak") {
        void* volatile lost = std::malloc(4096);  // stored, so not optimised away; then dropped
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
