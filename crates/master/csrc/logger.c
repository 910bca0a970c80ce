/* The FMI 2.0 logger callback is C-variadic (printf-style), which stable Rust cannot
 * define. This shim formats the message with vsnprintf and forwards the finished text to
 * a Rust function through a pointer held in the component environment, so that C never
 * references a Rust symbol by name. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*pulsr_log_sink_fn)(void *ctx, const char *instance, int status,
                                  const char *category, const char *message);

/* Must match `LogEnv` in src/fmu/logger.rs (#[repr(C)]). */
typedef struct {
    pulsr_log_sink_fn sink;
    void *ctx;
} pulsr_log_env;

void pulsr_master_fmi2_logger(void *env, const char *instance, int status,
                              const char *category, const char *format, ...) {
    pulsr_log_env *e = (pulsr_log_env *)env;
    if (e == NULL || e->sink == NULL) {
        return;
    }
    if (format == NULL) {
        e->sink(e->ctx, instance, status, category, "(null format)");
        return;
    }
    char small[512];
    va_list ap;
    va_start(ap, format);
    int n = vsnprintf(small, sizeof small, format, ap);
    va_end(ap);
    if (n < 0) {
        e->sink(e->ctx, instance, status, category, format);
        return;
    }
    if ((size_t)n < sizeof small) {
        e->sink(e->ctx, instance, status, category, small);
        return;
    }
    char *big = (char *)malloc((size_t)n + 1);
    if (big == NULL) {
        e->sink(e->ctx, instance, status, category, small);
        return;
    }
    va_start(ap, format);
    vsnprintf(big, (size_t)n + 1, format, ap);
    va_end(ap);
    e->sink(e->ctx, instance, status, category, big);
    free(big);
}
