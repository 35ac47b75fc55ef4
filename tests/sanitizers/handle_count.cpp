// Counts the MPI and OSMesa handles a process creates and frees, for the sanitizer run
// (scripts/test.sh; docs/RELIABILITY.md#sanitizers): preloaded into every MPI process of the
// tests (LD_PRELOAD), it wraps the calls through MPI's profiling interface (PMPI_*) and OSMesa's
// through the next definition (dlsym RTLD_NEXT). LeakSanitizer cannot tell a communicator,
// datatype, window or GL context that kdswap forgot from Open MPI's and Mesa's own allocations,
// whose stacks lsan.supp must suppress by library; this can: at MPI_Finalize every
// communicator, group, datatype, window, info object and request that the process created
// must have been freed (or completed), and at exit every OSMesa context destroyed. A handle
// left over is one line on stderr naming the kind and the count, and the process exits 23,
// the sanitizer run's code for a finding (never kdswap's own 1).
#include <dlfcn.h>
#include <mpi.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>

namespace {

enum Kind { kComm, kGroup, kType, kWin, kInfo, kRequest, kContext, kKinds };
const char* const kNames[kKinds] = {"communicator", "group",   "datatype",      "window",
                                    "info object",  "request", "OSMesa context"};
std::atomic<long> live[kKinds];
std::atomic<bool> found{false};

void created(Kind k, int result) {
    if (result == MPI_SUCCESS) ++live[k];
}
void freed(Kind k, int result) {
    if (result == MPI_SUCCESS) --live[k];
}

// Reports every kind still live among `first`..`last`; true when one was.
bool report(int first, int last, const char* when) {
    bool any = false;
    for (int k = first; k <= last; ++k)
        if (live[k] != 0) {
            std::fprintf(stderr, "handle_count[%d]: %ld %s(s) not freed %s\n",
                         static_cast<int>(getpid()), live[k].load(), kNames[k], when);
            any = true;
        }
    return any;
}

// After everything else at exit (this runs first among the atexit handlers registered later,
// none of which can then change the verdict): a handle left is a finding.
struct AtExit {
    ~AtExit() {
        if (report(kContext, kContext, "at exit")) found = true;
        if (found) _exit(23);
    }
} atExit;

}  // namespace

extern "C" {

int MPI_Comm_split(MPI_Comm comm, int color, int key, MPI_Comm* out) {
    const int r = PMPI_Comm_split(comm, color, key, out);
    if (*out != MPI_COMM_NULL) created(kComm, r);
    return r;
}
int MPI_Comm_split_type(MPI_Comm comm, int type, int key, MPI_Info info, MPI_Comm* out) {
    const int r = PMPI_Comm_split_type(comm, type, key, info, out);
    if (*out != MPI_COMM_NULL) created(kComm, r);
    return r;
}
int MPI_Comm_dup(MPI_Comm comm, MPI_Comm* out) {
    const int r = PMPI_Comm_dup(comm, out);
    created(kComm, r);
    return r;
}
int MPI_Comm_create(MPI_Comm comm, MPI_Group group, MPI_Comm* out) {
    const int r = PMPI_Comm_create(comm, group, out);
    if (*out != MPI_COMM_NULL) created(kComm, r);
    return r;
}
int MPI_Comm_free(MPI_Comm* comm) {
    const int r = PMPI_Comm_free(comm);
    freed(kComm, r);
    return r;
}

int MPI_Comm_group(MPI_Comm comm, MPI_Group* group) {
    const int r = PMPI_Comm_group(comm, group);
    created(kGroup, r);
    return r;
}
int MPI_Group_incl(MPI_Group group, int n, const int ranks[], MPI_Group* out) {
    const int r = PMPI_Group_incl(group, n, ranks, out);
    created(kGroup, r);
    return r;
}
int MPI_Group_free(MPI_Group* group) {
    const int r = PMPI_Group_free(group);
    freed(kGroup, r);
    return r;
}

int MPI_Type_contiguous(int count, MPI_Datatype old, MPI_Datatype* out) {
    const int r = PMPI_Type_contiguous(count, old, out);
    created(kType, r);
    return r;
}
int MPI_Type_vector(int count, int length, int stride, MPI_Datatype old, MPI_Datatype* out) {
    const int r = PMPI_Type_vector(count, length, stride, old, out);
    created(kType, r);
    return r;
}
int MPI_Type_create_hvector(int count, int length, MPI_Aint stride, MPI_Datatype old,
                            MPI_Datatype* out) {
    const int r = PMPI_Type_create_hvector(count, length, stride, old, out);
    created(kType, r);
    return r;
}
int MPI_Type_create_struct(int count, const int lengths[], const MPI_Aint displacements[],
                           const MPI_Datatype types[], MPI_Datatype* out) {
    const int r = PMPI_Type_create_struct(count, lengths, displacements, types, out);
    created(kType, r);
    return r;
}
int MPI_Type_create_resized(MPI_Datatype old, MPI_Aint lb, MPI_Aint extent, MPI_Datatype* out) {
    const int r = PMPI_Type_create_resized(old, lb, extent, out);
    created(kType, r);
    return r;
}
int MPI_Type_free(MPI_Datatype* type) {
    const int r = PMPI_Type_free(type);
    freed(kType, r);
    return r;
}

int MPI_Win_allocate_shared(MPI_Aint size, int unit, MPI_Info info, MPI_Comm comm, void* base,
                            MPI_Win* win) {
    const int r = PMPI_Win_allocate_shared(size, unit, info, comm, base, win);
    created(kWin, r);
    return r;
}
int MPI_Win_allocate(MPI_Aint size, int unit, MPI_Info info, MPI_Comm comm, void* base,
                     MPI_Win* win) {
    const int r = PMPI_Win_allocate(size, unit, info, comm, base, win);
    created(kWin, r);
    return r;
}
int MPI_Win_create(void* base, MPI_Aint size, int unit, MPI_Info info, MPI_Comm comm,
                   MPI_Win* win) {
    const int r = PMPI_Win_create(base, size, unit, info, comm, win);
    created(kWin, r);
    return r;
}
int MPI_Win_free(MPI_Win* win) {
    const int r = PMPI_Win_free(win);
    freed(kWin, r);
    return r;
}

int MPI_Info_create(MPI_Info* info) {
    const int r = PMPI_Info_create(info);
    created(kInfo, r);
    return r;
}
int MPI_Info_free(MPI_Info* info) {
    const int r = PMPI_Info_free(info);
    freed(kInfo, r);
    return r;
}

// Requests: each non-blocking call makes one, which a completed test or wait (or a free) ends.
int MPI_Isend(const void* buf, int count, MPI_Datatype type, int dest, int tag, MPI_Comm comm,
              MPI_Request* request) {
    const int r = PMPI_Isend(buf, count, type, dest, tag, comm, request);
    created(kRequest, r);
    return r;
}
int MPI_Irecv(void* buf, int count, MPI_Datatype type, int source, int tag, MPI_Comm comm,
              MPI_Request* request) {
    const int r = PMPI_Irecv(buf, count, type, source, tag, comm, request);
    created(kRequest, r);
    return r;
}
int MPI_Ibcast(void* buf, int count, MPI_Datatype type, int root, MPI_Comm comm,
               MPI_Request* request) {
    const int r = PMPI_Ibcast(buf, count, type, root, comm, request);
    created(kRequest, r);
    return r;
}
int MPI_Igather(const void* send, int sendCount, MPI_Datatype sendType, void* receive,
                int receiveCount, MPI_Datatype receiveType, int root, MPI_Comm comm,
                MPI_Request* request) {
    const int r = PMPI_Igather(send, sendCount, sendType, receive, receiveCount, receiveType, root,
                               comm, request);
    created(kRequest, r);
    return r;
}
int MPI_Ibarrier(MPI_Comm comm, MPI_Request* request) {
    const int r = PMPI_Ibarrier(comm, request);
    created(kRequest, r);
    return r;
}
int MPI_Iallreduce(const void* send, void* receive, int count, MPI_Datatype type, MPI_Op op,
                   MPI_Comm comm, MPI_Request* request) {
    const int r = PMPI_Iallreduce(send, receive, count, type, op, comm, request);
    created(kRequest, r);
    return r;
}
int MPI_Iallgather(const void* send, int sendCount, MPI_Datatype sendType, void* receive,
                   int receiveCount, MPI_Datatype receiveType, MPI_Comm comm,
                   MPI_Request* request) {
    const int r = PMPI_Iallgather(send, sendCount, sendType, receive, receiveCount, receiveType,
                                  comm, request);
    created(kRequest, r);
    return r;
}
int MPI_Ialltoall(const void* send, int sendCount, MPI_Datatype sendType, void* receive,
                  int receiveCount, MPI_Datatype receiveType, MPI_Comm comm, MPI_Request* request) {
    const int r = PMPI_Ialltoall(send, sendCount, sendType, receive, receiveCount, receiveType,
                                 comm, request);
    created(kRequest, r);
    return r;
}
int MPI_Ialltoallv(const void* send, const int sendCounts[], const int sendAt[],
                   MPI_Datatype sendType, void* receive, const int receiveCounts[],
                   const int receiveAt[], MPI_Datatype receiveType, MPI_Comm comm,
                   MPI_Request* request) {
    const int r = PMPI_Ialltoallv(send, sendCounts, sendAt, sendType, receive, receiveCounts,
                                  receiveAt, receiveType, comm, request);
    created(kRequest, r);
    return r;
}
int MPI_Igatherv(const void* send, int sendCount, MPI_Datatype sendType, void* receive,
                 const int receiveCounts[], const int receiveAt[], MPI_Datatype receiveType,
                 int root, MPI_Comm comm, MPI_Request* request) {
    const int r = PMPI_Igatherv(send, sendCount, sendType, receive, receiveCounts, receiveAt,
                                receiveType, root, comm, request);
    created(kRequest, r);
    return r;
}
int MPI_Request_free(MPI_Request* request) {
    const int r = PMPI_Request_free(request);
    freed(kRequest, r);
    return r;
}
int MPI_Test(MPI_Request* request, int* flag, MPI_Status* status) {
    const bool active = *request != MPI_REQUEST_NULL;
    const int r = PMPI_Test(request, flag, status);
    if (active && *flag) freed(kRequest, r);
    return r;
}
int MPI_Testany(int count, MPI_Request requests[], int* index, int* flag, MPI_Status* status) {
    const int r = PMPI_Testany(count, requests, index, flag, status);
    if (*flag && *index != MPI_UNDEFINED) freed(kRequest, r);
    return r;
}
int MPI_Testsome(int count, MPI_Request requests[], int* done, int indices[],
                 MPI_Status statuses[]) {
    const int r = PMPI_Testsome(count, requests, done, indices, statuses);
    if (r == MPI_SUCCESS && *done != MPI_UNDEFINED) live[kRequest] -= *done;
    return r;
}
int MPI_Wait(MPI_Request* request, MPI_Status* status) {
    const bool active = *request != MPI_REQUEST_NULL;
    const int r = PMPI_Wait(request, status);
    if (active) freed(kRequest, r);
    return r;
}
int MPI_Waitall(int count, MPI_Request requests[], MPI_Status statuses[]) {
    int active = 0;
    for (int i = 0; i < count; ++i) active += requests[i] != MPI_REQUEST_NULL;
    const int r = PMPI_Waitall(count, requests, statuses);
    if (r == MPI_SUCCESS) live[kRequest] -= active;
    return r;
}
int MPI_Waitany(int count, MPI_Request requests[], int* index, MPI_Status* status) {
    const int r = PMPI_Waitany(count, requests, index, status);
    if (*index != MPI_UNDEFINED) freed(kRequest, r);
    return r;
}

int MPI_Finalize() {
    if (report(kComm, kRequest, "at MPI_Finalize")) found = true;
    return PMPI_Finalize();
}

// OSMesa (Mesa's libOSMesa): the context kdswap creates and must destroy.
using OSMesaContext = struct osmesa_context*;
OSMesaContext OSMesaCreateContextAttribs(const int* attributes, OSMesaContext share) {
    using Create = OSMesaContext (*)(const int*, OSMesaContext);
    static const auto next = reinterpret_cast<Create>(dlsym(RTLD_NEXT, __func__));
    const OSMesaContext context = next(attributes, share);
    if (context) ++live[kContext];
    return context;
}
void OSMesaDestroyContext(OSMesaContext context) {
    using Destroy = void (*)(OSMesaContext);
    static const auto next = reinterpret_cast<Destroy>(dlsym(RTLD_NEXT, __func__));
    if (context) --live[kContext];
    next(context);
}

}  // extern "C"
