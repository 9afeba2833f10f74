/*
 * codes.c - the protocol's code tables (codes.h).
 */
#include "codes.h"

#include <string.h>

static const char *const proto_names[] = {
#define MP__PNAME(e, name, exit, reg, text) name,
    MP_PROTO_ERRORS(MP__PNAME)
#undef MP__PNAME
};

static const char *const proto_texts[] = {
#define MP__PTEXT(e, name, exit, reg, text) text,
    MP_PROTO_ERRORS(MP__PTEXT)
#undef MP__PTEXT
};

static const unsigned char proto_exits[] = {
#define MP__PEXIT(e, name, exit, reg, text) exit,
    MP_PROTO_ERRORS(MP__PEXIT)
#undef MP__PEXIT
};

static const unsigned short proto_regs[] = {
#define MP__PREG(e, name, exit, reg, text) reg,
    MP_PROTO_ERRORS(MP__PREG)
#undef MP__PREG
};

int mp_proto_code_exit(int code)
{
    if (code > MP_PROTO_FIRST && code < MP_PROTO_LAST) return proto_exits[code - MP_PROTO_FIRST - 1];
    return mp_code_exit(code);
}

int mp_proto_code_register(int code)
{
    if (code > MP_PROTO_FIRST && code < MP_PROTO_LAST) return proto_regs[code - MP_PROTO_FIRST - 1];
    return mp_code_register(code);
}

const char *mp_proto_code_name(int code)
{
    if (code > MP_PROTO_FIRST && code < MP_PROTO_LAST) return proto_names[code - MP_PROTO_FIRST - 1];
    return mp_code_name(code);
}

const char *mp_proto_strerror(int code)
{
    if (code > MP_PROTO_FIRST && code < MP_PROTO_LAST) return proto_texts[code - MP_PROTO_FIRST - 1];
    return mp_strerror(code);
}

int mp_proto_code_of(const char *name)
{
    for (int k = 0; k < MP__NCODES; k++)
        if (!strcmp(mp_code_name(k), name)) return k;
    for (int k = MP_PROTO_FIRST + 1; k < MP_PROTO_LAST; k++)
        if (!strcmp(proto_names[k - MP_PROTO_FIRST - 1], name)) return k;
    return -1;
}
