// SIGINT and SIGTERM end a run at the next frame boundary instead of killing it mid-frame: the
// host notes the signal and its frame source ends the session (a batch as a failure, a control
// or viewer session as a normal end), then every rank leaves on the host's last message. The
// render ranks ignore both signals, so that they are still there to receive it (mpirun follows
// its SIGTERM with SIGKILL should the host not answer).
#pragma once

namespace kdswap::host {

void installStopHandlers();  // the host
void ignoreStopSignals();    // a render rank
// Whether SIGINT or SIGTERM has arrived (async-signal-safe flag).
bool stopRequested();
// Its name ("SIGINT", "SIGTERM"), or "" before any.
const char* stopSignalName();

}  // namespace kdswap::host
