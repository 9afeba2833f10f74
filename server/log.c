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

static int is_number(const char *v, size_t n)
{
    size_t i = v[0] == '-', digits = 0, dots = 0;
    for (; i < n; i++) {
        if (v[i] >= '0' && v[i] <= '9') digits++;
        else if (v[i] == '.' && !dots++) continue;
        else return 0;
    }
    return digits > 0;
}

/* The message's key=value words (key: [a-z_]+, up to a ':' that ends the
 * fields) as JSON members, ",\"key\":value" each, into out: numbers as
 * numbers, a value that is JSON text already (a job id: "\"h1\"", 42,
 * null) as it is, anything else as a string. */
static void fields(const char *msg, char *out, size_t n)
{
    size_t k = 0;
    out[0] = 0;
    for (const char *p = msg; *p && k + 8 < n;) {
        const char *w = p + strspn(p, " ");
        size_t len = strcspn(w, " "), key = strspn(w, "abcdefghijklmnopqrstuvwxyz_");
        if (!len) break;
        p = w + len;
        if (key == 0 || key >= len || w[key] != '=') continue;
        const char *v = w + key + 1;
        size_t vn = len - key - 1;
        int colon = vn && v[vn - 1] == ':'; /* "code=busy: message": the last field */
        if (colon) vn--;
        char val[512];
        int raw = is_number(v, vn) || (vn >= 2 && v[0] == '"' && v[vn - 1] == '"') || (vn == 4 && !strncmp(v, "null", 4));
        if (raw) snprintf(val, sizeof val, "%.*s", (int)vn, v);
        else {
            char tmp[256];
            snprintf(tmp, sizeof tmp, "%.*s", (int)(vn < 255 ? vn : 255), v);
            val[0] = '"';
            escape(tmp, val + 1, sizeof val - 2);
            strcat(val, "\"");
        }
        int m = snprintf(out + k, n - k, ",\"%.*s\":%s", (int)key, w, val);
        if (m < 0 || (size_t)m >= n - k) {
            out[k] = 0;
            break;
        }
        k += (size_t)m;
        if (colon) break;
    }
}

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
        char esc[1536], fl[1024];
        escape(msg, esc, sizeof esc);
        fields(msg, fl, sizeof fl);
        n = (size_t)snprintf(line, sizeof line - 1, "{\"ts\":\"%s\",\"level\":\"%s\",\"msg\":\"%s\"%s}", stamp, names[l],
                             esc, fl);
        if (n >= sizeof line - 1) n = (size_t)snprintf(line, sizeof line - 1, "{\"ts\":\"%s\",\"level\":\"%s\",\"msg\":\"(too long)\"}", stamp, names[l]);
    } else {
        n = (size_t)snprintf(line, sizeof line - 1, "%s %s: %s", stamp, names[l], msg);
        if (n >= sizeof line - 1) n = sizeof line - 2;
    }
    line[n++] = '\n';
    ssize_t w = write(2, line, n);
    (void)w;
}
