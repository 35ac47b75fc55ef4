// The memory a rank may use for a volume, and the check made before the big allocations: what
// a header claims is compared with the limit (`--max-memory`) before any of it is allocated, so
// a file that claims more than the machine holds gets one line, not std::bad_alloc or the OOM
// killer.
#pragma once

#include <string>

namespace kdswap {

// Physical memory of this machine in bytes (sysconf); 0 when unknown.
long long physicalMemoryBytes();

// The ranks of this job on this machine, as the MPI launcher tells them (Open MPI's
// OMPI_COMM_WORLD_LOCAL_SIZE, MPICH's MPI_LOCALNRANKS); 1 without a launcher.
int ranksOnThisNode();

// The default limit per rank: 3/4 of physical memory shared by `ranksOnNode` ranks (at least
// 1 GiB; 16 GiB when physical memory is unknown).
long long defaultMemoryLimit(int ranksOnNode);

// "4G", "512M", "1.5G", "64K" (powers of 1024) or plain bytes; throws kdswap::Error naming
// `what` otherwise, or when the size is not positive.
long long parseByteSize(const std::string& text, const std::string& what);

// "1.50 GiB", "12.0 MiB", "512 bytes".
std::string formatBytes(long long bytes);

// Throws kdswap::Error "WHAT: needs SIZE for PURPOSE, more than the limit of LIMIT per rank
// (--max-memory)" when bytes > limit.
void checkMemory(long long bytes, long long limit, const std::string& what,
                 const std::string& purpose);

}  // namespace kdswap
