/*
 * log.c - stderr logging (log.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "log.h"

#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static atomic_int threshold = MP_LOG_INFO;
static const char *const names[] = {"error", "warn", "info", "debug"};

void mp_log_set_level(mp_log_level l)
{
    atomic_store(&threshold, (int)l);
}

int mp_log_parse_level(const char *s)
{
    for (int k = 0; k < 4; k++)
        if (!strcmp(s, names[k])) return k;
    return -1;
}

int mp_log_enabled(mp_log_level l)
{
    return (int)l <= atomic_load(&threshold);
}

void mp_log(mp_log_level l, const char *fmt, ...)
{
    if (!mp_log_enabled(l)) return;
    char line[1024];
    struct timespec ts;
    struct tm tm;
    clock_gettime(CLOCK_REALTIME, &ts);
    gmtime_r(&ts.tv_sec, &tm);
    size_t n = strftime(line, sizeof line, "%Y-%m-%dT%H:%M:%S", &tm);
    n += (size_t)snprintf(line + n, sizeof line - n, ".%03ldZ %s: ", ts.tv_nsec / 1000000, names[l]);
    va_list ap;
    va_start(ap, fmt);
    int m = vsnprintf(line + n, sizeof line - n - 1, fmt, ap);
    va_end(ap);
    n = m < 0 ? n : n + (size_t)m >= sizeof line - 1 ? sizeof line - 2 : n + (size_t)m;
    line[n++] = '\n';
    ssize_t w = write(2, line, n);
    (void)w;
}
