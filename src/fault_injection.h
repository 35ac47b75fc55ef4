// Injected faults, for the tests of failures across ranks (docs/RELIABILITY.md): with
// KDSWAP_FAULT="RANK:PHASE:FRAME:ACTION" set, rank RANK (of MPI_COMM_WORLD; the host is 0), on
// reaching phase PHASE (broadcast, render, composite, gather or write: src/frame_times.h) of
// frame FRAME (counted from 0 by the rank's own loop; "*": every frame), or PHASE "load"
// (kLoadFault: a render rank's brick load, before its reads; FRAME is 0), does ACTION:
//   fail   returns the failure "injected fault: …", which the caller takes as the phase's, as
//          a failing read, shader or write would be;
//   stall  sleeps until it is killed, as a rank on a hung filesystem or stopped would;
//   exit   ends the process at once with code 3, as a crash would;
//   leak   allocates 4 KiB, drops the pointer and goes on: the leak that the sanitizer run's
//          leak check must report from that rank (tests/host/fault_test.cpp);
//   leakN  the same with N bytes (e.g. "0:write:*:leak300", the leak of 300 bytes a frame
//          that the soaks must catch: docs/RELIABILITY.md#soak).
// Unset (always, outside tests), faultPoint costs one comparison and returns "".
#pragma once

#include <string>

namespace kdswap {

// The PHASE "load": not a frame's phase.
constexpr int kLoadFault = 100;

std::string faultPoint(int rank, int phase, int frame);

}  // namespace kdswap
