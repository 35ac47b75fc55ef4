// The bytes a process holds on the heap, for the soaks (scripts/soak_measure.py;
// docs/RELIABILITY.md#soak): preloaded (LD_PRELOAD) into the session's processes, it wraps
// malloc, calloc, realloc, free and the aligned allocations around glibc's own (__libc_*),
// keeps the usable size of every live block in one counter, and publishes that counter in a
// file of its own, KDSWAP_HEAP_COUNT_DIR/heap-PID (8 bytes, mapped shared, so a reader sees it
// as it changes without asking the process anything).
//
// Resident memory (VmRSS) cannot show a small leak: glibc serves a leaked block from pages the
// heap already holds, so a process that leaks 300 bytes a frame showed no growth in its VmRSS
// over 1,350 frames while its free pages were used up. The live bytes show every block.
// Without KDSWAP_HEAP_COUNT_DIR the library counts and publishes nothing.
#include <fcntl.h>
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <new>

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}

namespace {

std::atomic<long long> unpublished{0};
std::atomic<long long>* live = &unpublished;  // the published counter once mapped
char path[4096];

void add(void* p) {
    if (p)
        live->fetch_add(static_cast<long long>(malloc_usable_size(p)), std::memory_order_relaxed);
}
void remove(void* p) {
    if (p)
        live->fetch_sub(static_cast<long long>(malloc_usable_size(p)), std::memory_order_relaxed);
}

// Maps the counter's file before main, while the process has one thread; blocks allocated
// until then are carried over.
__attribute__((constructor)) void publish() {
    const char* dir = std::getenv("KDSWAP_HEAP_COUNT_DIR");
    if (!dir || !*dir) return;
    std::snprintf(path, sizeof path, "%s/heap-%d", dir, static_cast<int>(getpid()));
    const int fd = open(path, O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) return;
    void* page = MAP_FAILED;
    if (ftruncate(fd, sizeof(long long)) == 0)
        page = mmap(nullptr, sizeof(long long), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    close(fd);
    if (page == MAP_FAILED) return;
    auto* counter = new (page) std::atomic<long long>(unpublished.load());
    live = counter;
}

__attribute__((destructor)) void unpublish() {
    if (path[0]) unlink(path);
}

}  // namespace

extern "C" {

void* malloc(std::size_t size) {
    void* p = __libc_malloc(size);
    add(p);
    return p;
}
void* calloc(std::size_t n, std::size_t size) {
    void* p = __libc_calloc(n, size);
    add(p);
    return p;
}
void* realloc(void* old, std::size_t size) {
    const long long before = old ? static_cast<long long>(malloc_usable_size(old)) : 0;
    void* p = __libc_realloc(old, size);
    if (p || size == 0) live->fetch_sub(before, std::memory_order_relaxed);
    add(p);
    return p;
}
void free(void* p) {
    remove(p);
    __libc_free(p);
}
void* memalign(std::size_t alignment, std::size_t size) {
    void* p = __libc_memalign(alignment, size);
    add(p);
    return p;
}
void* aligned_alloc(std::size_t alignment, std::size_t size) { return memalign(alignment, size); }
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
    if (alignment % sizeof(void*) != 0 || (alignment & (alignment - 1)) != 0) return EINVAL;
    void* p = memalign(alignment, size);
    if (!p) return ENOMEM;
    *out = p;
    return 0;
}
void* valloc(std::size_t size) { return memalign(static_cast<std::size_t>(getpagesize()), size); }
void* pvalloc(std::size_t size) {
    const std::size_t page = static_cast<std::size_t>(getpagesize());
    return memalign(page, (size + page - 1) / page * page);
}

}  // extern "C"
