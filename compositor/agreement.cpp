// Success agreement across ranks (see agreement.h): two allreduces, and one message from the
// first failing rank to the reporter.
#include "compositor/agreement.h"

#include <cstdint>
#include <vector>

#include "src/log.h"

namespace kdswap::comp {

bool agreeOnSuccess(const Communicator& comm, int reporter, const std::string& failure,
                    std::string* message) {
    constexpr int kTagSize = 7, kTagText = 8;
    const int failed = failure.empty() ? 0 : 1;
    if (comm.allMin(1 - failed) == 1) return true;
    const int first = comm.allMin(failed ? comm.rank() : comm.size());
    if (first == reporter) {
        if (comm.rank() == reporter && message) *message = failure;
        if (comm.rank() == reporter && !message) logError(failure);
        return false;
    }
    if (comm.rank() == first) {
        const std::uint64_t size = failure.size();
        comm.send(&size, sizeof size, reporter, kTagSize);
        comm.send(failure.data(), failure.size(), reporter, kTagText);
    } else if (comm.rank() == reporter) {
        std::uint64_t size = 0;
        comm.recv(&size, sizeof size, first, kTagSize);
        std::vector<char> bytes(size);
        comm.recv(bytes.data(), size, first, kTagText);
        if (message) {
            *message = fmt("rank ", first, ": ", std::string(bytes.begin(), bytes.end()));
            return false;
        }
        const int own = logRank();
        setLogRank(first, true);
        logError(std::string(bytes.begin(), bytes.end()));
        setLogRank(own, true);
    }
    return false;
}

}  // namespace kdswap::comp
