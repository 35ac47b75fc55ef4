// Agreeing on success at a phase boundary, so that a failure on one rank never leaves the
// others blocked in a collective: every rank of `comm` calls it with its failure message
// (empty for success) and all learn the same verdict. On failure the lowest failing rank's
// message reaches `reporter`, which prints it once: one error line however many ranks failed.
#pragma once

#include <string>

#include "compositor/communicator.h"

namespace kdswap::comp {

// Collective over `comm`. Returns true when every rank succeeded. With `message`, the reporter
// gets the first failure's message there instead of printing it (a command's error reply).
bool agreeOnSuccess(const Communicator& comm, int reporter, const std::string& failure,
                    std::string* message = nullptr);

}  // namespace kdswap::comp
