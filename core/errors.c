/*
 * errors.c - the error vocabulary of the core (the MP_ERRORS table's rows:
 * names, exit statuses, registers, HTTP statuses, descriptions) and the
 * cancel/deadline checks.
 */
#define _POSIX_C_SOURCE 200809L
#include "errors.h"

#include <stdarg.h>
#include <stdio.h>
#include <time.h>

/* The table's rows, as libuv keeps its errors: one array, one expansion. */
static const mp_code_row rows[] = {
#define MP__ROW(e, name, exit, reg, http, text) {name, text, exit, reg, http},
    MP_ERRORS(MP__ROW)
#undef MP__ROW
};

static const mp_code_row *row(int code)
{
    return code >= 0 && code < MP__NCODES ? &rows[code] : NULL;
}

int mp_code_exit(int code)
{
    return row(code) ? row(code)->exit : 1;
}

int mp_code_register(int code)
{
    return row(code) ? row(code)->reg : 255;
}

int mp_code_http(int code)
{
    return row(code) ? row(code)->http : 500;
}

const char *mp_code_name(int code)
{
    return row(code) ? row(code)->name : "unknown";
}

const char *mp_strerror(int code)
{
    return row(code) ? row(code)->text : "unknown error";
}

int mp_error_set(mp_error *err, int code, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        err->code = code;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
    }
    return code;
}

int64_t mp_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

int mp__interrupted(const mp_ctx *ctx, mp_error *err)
{
    if (!ctx) return MP_OK;
    if (ctx->cancel && atomic_load_explicit(ctx->cancel, memory_order_relaxed))
        return mp__seterr(err, MP_ECANCELED, "canceled by the caller");
    if (ctx->deadline_ns && mp_now_ns() > ctx->deadline_ns)
        return mp__seterr(err, MP_EDEADLINE, "deadline passed");
    return MP_OK;
}
