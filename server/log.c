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
static atomic_int json;

void mp_log_set_json(int on)
{
    atomic_store(&json, on);
}

/* msg as a JSON string's contents into out (n bytes, NUL-terminated). */
static size_t escape(const char *msg, char *out, size_t n)
{
    size_t k = 0;
    for (const unsigned char *p = (const unsigned char *)msg; *p && k + 7 < n; p++) {
        if (*p == '"' || *p == '\\') out[k++] = '\\', out[k++] = (char)*p;
        else if (*p < 0x20) k += (size_t)snprintf(out + k, n - k, "\\u%04x", *p);
        else out[k++] = (char)*p;
    }
    out[k] = 0;
    return k;
}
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
    char stamp[40], msg[1024];
    size_t n = strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%S", &tm);
    snprintf(stamp + n, sizeof stamp - n, ".%03ldZ", ts.tv_nsec / 1000000);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (atomic_load(&json)) {
        char esc[1536];
        escape(msg, esc, sizeof esc);
        n = (size_t)snprintf(line, sizeof line - 1, "{\"ts\":\"%s\",\"level\":\"%s\",\"msg\":\"%s\"}", stamp, names[l], esc);
        if (n >= sizeof line - 1) n = (size_t)snprintf(line, sizeof line - 1, "{\"ts\":\"%s\",\"level\":\"%s\",\"msg\":\"(too long)\"}", stamp, names[l]);
    } else {
        n = (size_t)snprintf(line, sizeof line - 1, "%s %s: %s", stamp, names[l], msg);
        if (n >= sizeof line - 1) n = sizeof line - 2;
    }
    line[n++] = '\n';
    ssize_t w = write(2, line, n);
    (void)w;
}
