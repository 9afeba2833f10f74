/*
 * errors.c - the error vocabulary of the core (names and descriptions from
 * the MP_ERRORS X-macro) and the cancel/deadline checks.
 */
#define _POSIX_C_SOURCE 200809L
#include "errors.h"

#include <stdarg.h>
#include <stdio.h>
#include <time.h>

static const char *const code_names[] = {
#define MP__NAME(e, name, exit, reg, text) name,
    MP_ERRORS(MP__NAME)
#undef MP__NAME
};

static const char *const code_texts[] = {
#define MP__TEXT(e, name, exit, reg, text) text,
    MP_ERRORS(MP__TEXT)
#undef MP__TEXT
};

static const unsigned char code_exits[] = {
#define MP__EXIT(e, name, exit, reg, text) exit,
    MP_ERRORS(MP__EXIT)
#undef MP__EXIT
};

static const unsigned short code_regs[] = {
#define MP__REG(e, name, exit, reg, text) reg,
    MP_ERRORS(MP__REG)
#undef MP__REG
};

int mp_code_exit(int code)
{
    return code >= 0 && code < MP__NCODES ? code_exits[code] : 1;
}

int mp_code_register(int code)
{
    return code >= 0 && code < MP__NCODES ? code_regs[code] : 255;
}

const char *mp_code_name(int code)
{
    return code >= 0 && code < MP__NCODES ? code_names[code] : "unknown";
}

const char *mp_strerror(int code)
{
    return code >= 0 && code < MP__NCODES ? code_texts[code] : "unknown error";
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
