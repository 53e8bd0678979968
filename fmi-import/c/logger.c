/*
 * C side of fmi-import's FMI 2.0 callbacks (FMI 2.0.x section 2.1.5).
 *
 * fmi2CallbackLogger is variadic (printf-style), which stable Rust cannot define. This shim
 * formats the message with vsnprintf and forwards the finished text to the Rust sink
 * fmi_import_log_sink (src/logging.rs), together with componentEnvironment, which the Rust
 * side set to the instance's own log store.
 *
 * Formatting: one vsnprintf into a stack buffer; if the text does not fit, the exact length
 * is known from that call and a heap buffer of that size is used with a va_copy of the
 * arguments. Texts longer than FMI_IMPORT_MAX_LOG_MESSAGE bytes (or when malloc fails) are cut
 * and the sink is told the full length so it can mark the record as truncated.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>

/* Must equal fmi_import::ffi::MAX_LOG_MESSAGE (a Rust test checks this). */
#define FMI_IMPORT_MAX_LOG_MESSAGE ((size_t)1 << 20)

/* Flags for the sink. */
#define FMI_IMPORT_LOG_NULL_MESSAGE 1 /* the FMU passed message == NULL */
#define FMI_IMPORT_LOG_FORMAT_ERROR 2 /* vsnprintf failed; `message` is the raw format */

/* Defined in Rust (src/logging.rs). `message` points to `length` bytes of text (followed by a
 * NUL); `full_length` is the length the formatted text would have had without truncation. */
extern void fmi_import_log_sink(void *env, const char *instance_name, int status,
                                const char *category, const char *message, size_t length,
                                size_t full_length, int flags);

size_t fmi_import_max_log_message(void) { return FMI_IMPORT_MAX_LOG_MESSAGE; }

void fmi_import_logger(void *env, const char *instance_name, int status, const char *category,
                       const char *message, ...) {
    char small[1024];
    va_list args;
    va_list retry;
    int n;

    if (message == NULL) {
        fmi_import_log_sink(env, instance_name, status, category, "", 0, 0,
                            FMI_IMPORT_LOG_NULL_MESSAGE);
        return;
    }

    va_start(args, message);
    va_copy(retry, args);
    n = vsnprintf(small, sizeof small, message, args);
    va_end(args);

    if (n < 0) {
        size_t raw = 0;
        while (message[raw] != '\0') raw++;
        fmi_import_log_sink(env, instance_name, status, category, message, raw, raw,
                            FMI_IMPORT_LOG_FORMAT_ERROR);
    } else if ((size_t)n < sizeof small) {
        fmi_import_log_sink(env, instance_name, status, category, small, (size_t)n, (size_t)n, 0);
    } else {
        size_t full = (size_t)n;
        size_t keep = full < FMI_IMPORT_MAX_LOG_MESSAGE ? full : FMI_IMPORT_MAX_LOG_MESSAGE;
        char *big = (char *)malloc(keep + 1);
        if (big == NULL) {
            /* Out of memory: forward what fits in the stack buffer, marked as truncated. */
            fmi_import_log_sink(env, instance_name, status, category, small, sizeof small - 1,
                                full, 0);
        } else {
            int m = vsnprintf(big, keep + 1, message, retry);
            if (m < 0) {
                fmi_import_log_sink(env, instance_name, status, category, small,
                                    sizeof small - 1, full, 0);
            } else {
                fmi_import_log_sink(env, instance_name, status, category, big, keep, full, 0);
            }
            free(big);
        }
    }
    va_end(retry);
}

void *fmi_import_allocate_memory(size_t nobj, size_t size) { return calloc(nobj, size); }

void fmi_import_free_memory(void *obj) { free(obj); }
