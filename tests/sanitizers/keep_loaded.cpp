// A dlclose that closes nothing, preloaded (LD_PRELOAD) into every process of the sanitizer
// run's host tests (scripts/test.sh --sanitize; docs/RELIABILITY.md#sanitizers). Open MPI
// unloads its components at MPI_Finalize, so by the time LeakSanitizer reports at the process's
// exit their code is gone and a leak's fast-unwound stack ends in "<unknown module>", which no
// suppression can match. With every library kept loaded to the end, the stack names the
// component's file (mca_*.so), which tests/sanitizers/lsan.supp suppresses as Open MPI's, and
// what is left is kdswap's own. Built without the sanitizers, so that the processes that are
// not kdswap's (mpiexec, sh) load no sanitizer runtime with it.
extern "C" int dlclose(void* /*handle*/) { return 0; }
