// AddressSanitizer's defaults for Mimic's executables (the `mimic` binary here; the test
// executables compile this file too when MIMIC_SANITIZE is on). ASAN_OPTIONS given at run time
// are parsed after these and win.
//
// intercept_tls_get_addr=0: LeakSanitizer's stop-the-world tracer crashed at exit ("Tracer
// caught signal 11 ... LeakSanitizer has encountered a fatal error") after a viewer test had
// passed. With LSAN_OPTIONS=verbosity=1 the last thing it printed was a dynamic TLS block of a
// module Mesa loads with dlopen, at 0x16c9-0x18000027cb: a stale entry of the runtime's own
// __tls_get_addr bookkeeping, which it then scans. Not tracking dynamic TLS means blocks of
// dlopen'd modules (Mesa's, none of Mimic's: its thread_locals are in the executable's static
// TLS, which is still scanned) are not roots; that can only add a reported leak, never hide one.

#if defined(__SANITIZE_ADDRESS__)
#define MIMIC_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MIMIC_ASAN 1
#endif
#endif

#ifdef MIMIC_ASAN
extern "C" const char* __asan_default_options() {
  return "intercept_tls_get_addr=0";
}
#endif
