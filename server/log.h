/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * log.h - leveled logging to stderr for medialpartd (server log).
 *
 * One line per call, written with a single write(2) so lines from several
 * threads never interleave:  2026-12-14T10:00:00.123Z info: message, or
 * with json on {"ts":"2026-12-14T10:00:00.123Z","level":"info","msg":"message"}.
 */
#ifndef MP_SRV_LOG_H
#define MP_SRV_LOG_H

typedef enum mp_log_level { MP_LOG_ERROR, MP_LOG_WARN, MP_LOG_INFO, MP_LOG_DEBUG } mp_log_level;

/* Sets the threshold (default info); thread-safe to read afterwards. */
void mp_log_set_level(mp_log_level l);
/* Parses "error", "warn", "info" or "debug"; -1 if unknown. */
int mp_log_parse_level(const char *s);
int mp_log_enabled(mp_log_level l);
/* 1: each line is a JSON object {"ts", "level", "msg"} (--log-format json). */
void mp_log_set_json(int on);

void mp_log(mp_log_level l, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

#endif
