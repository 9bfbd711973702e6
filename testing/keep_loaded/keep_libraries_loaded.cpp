// Preloaded (LD_PRELOAD) into every process the asan test preset starts: dlclose leaves the
// library mapped. Mesa's EGL unloads its driver (swrast_dri.so) in eglTerminate while blocks
// the driver allocated are still held by the driver's own globals. LeakSanitizer, checking at
// exit, then no longer sees those globals and reports the blocks as leaked from
// "<unknown module>", a frame no suppression can name. With the driver mapped they stay
// reachable, as memory held by any loaded library's globals is; leaks of ours are still found.
extern "C" int dlclose(void* /*handle*/) { return 0; }
