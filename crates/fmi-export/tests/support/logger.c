/* A real variadic fmi2CallbackLogger for the tests: formats like a host would (vsnprintf of
 * the given format with the variadic arguments) and hands format and result to the Rust
 * sink. If the layer passed its text as the format, a '%' in it would show up mangled here. */
#include <stdarg.h>
#include <stdio.h>

extern void pulsr_test_log_sink(void *env, const char *instance, int status,
                                const char *category, const char *format,
                                const char *formatted) __attribute__((weak));

void pulsr_test_logger(void *env, const char *instance, int status,
                       const char *category, const char *format, ...) {
    char buf[8192];
    va_list ap;
    va_start(ap, format);
    vsnprintf(buf, sizeof buf, format, ap);
    va_end(ap);
    if (pulsr_test_log_sink)
        pulsr_test_log_sink(env, instance, status, category, format, buf);
}
