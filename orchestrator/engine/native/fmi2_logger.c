/* The FMI 2 logger callback in C: fmi2CallbackLogger is variadic (FMI 2.0.4 section 2.1.5:
 * "message" is a printf format with its arguments), which a ctypes callback cannot receive,
 * so this function formats the message with vsnprintf on any platform and hands the text,
 * with the instance it came from, to a non-variadic sink (a Python function).  Each FMU
 * instance passes its own ml_log_env as componentEnvironment: no global state. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*ml_log_sink)(void *owner, const char *instance, int status, const char *category, const char *text);

typedef struct {
    ml_log_sink sink;
    void *owner;  /* handed back to the sink: which master instance logged */
} ml_log_env;

void ml_fmi2_logger(void *env, const char *instance, int status, const char *category, const char *message, ...) {
    ml_log_env *e = (ml_log_env *)env;
    char small[1024], *text = small;
    va_list ap;
    int n;
    if (!e || !e->sink) return;
    if (!message) {
        e->sink(e->owner, instance, status, category, "");
        return;
    }
    va_start(ap, message);
    n = vsnprintf(small, sizeof small, message, ap);
    va_end(ap);
    if (n < 0) {
        text = (char *)message;  /* not formattable: the format as written */
    } else if ((size_t)n >= sizeof small && (text = (char *)malloc((size_t)n + 1)) != NULL) {
        va_start(ap, message);
        vsnprintf(text, (size_t)n + 1, message, ap);
        va_end(ap);
    } else if (!text) {
        text = small;  /* out of memory: the truncated text */
    }
    e->sink(e->owner, instance, status, category, text);
    if (text != small && text != message) free(text);
}
