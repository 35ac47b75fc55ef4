// SIGINT/SIGTERM handling (see stop_signals.h).
#include "host/stop_signals.h"

#include <signal.h>

#include <atomic>

namespace kdswap::host {
namespace {

std::atomic<int> gSignal{0};

void onStop(int signal) { gSignal = signal; }

}  // namespace

void installStopHandlers() {
    struct sigaction action {};
    action.sa_handler = onStop;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
}

void ignoreStopSignals() {
    signal(SIGINT, SIG_IGN);
    signal(SIGTERM, SIG_IGN);
}

bool stopRequested() { return gSignal != 0; }

const char* stopSignalName() {
    return gSignal == SIGINT ? "SIGINT" : gSignal == SIGTERM ? "SIGTERM" : "";
}

}  // namespace kdswap::host
