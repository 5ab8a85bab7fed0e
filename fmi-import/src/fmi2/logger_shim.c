/* The FMI 2.0 logger callback (fmi2CallbackLogger) is variadic: the FMU passes a printf format
 * and its arguments. Stable Rust cannot define a variadic function, so this shim formats the
 * message and forwards the finished string to the Rust side (ftsta_host_log_message in
 * src/fmu/logger.rs). NULL instance names, categories and formats are passed on as NULL; the
 * Rust side decides how to show them. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

/* fmi2Status is an int-sized enum; fmi2String is const char*. */
extern void ftsta_host_log_message(void *environment, const char *instance_name, int status,
                                   const char *category, const char *message);

void ftsta_host_logger(void *environment, const char *instance_name, int status,
                       const char *category, const char *format, ...) {
    if (format == NULL) {
        ftsta_host_log_message(environment, instance_name, status, category, NULL);
        return;
    }
    char small[512];
    va_list args;
    va_start(args, format);
    int needed = vsnprintf(small, sizeof small, format, args);
    va_end(args);
    if (needed < 0) {
        ftsta_host_log_message(environment, instance_name, status, category,
                               "(message could not be formatted)");
        return;
    }
    if ((size_t)needed < sizeof small) {
        ftsta_host_log_message(environment, instance_name, status, category, small);
        return;
    }
    /* Longer than the stack buffer: format again into a heap buffer of the exact size. */
    char *large = malloc((size_t)needed + 1);
    if (large == NULL) {
        ftsta_host_log_message(environment, instance_name, status, category, small);
        return;
    }
    va_start(args, format);
    vsnprintf(large, (size_t)needed + 1, format, args);
    va_end(args);
    ftsta_host_log_message(environment, instance_name, status, category, large);
    free(large);
}
