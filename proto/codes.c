/*
 * codes.c - the protocol's code tables (codes.h).
 */
#include "codes.h"

#include <string.h>

/* The table's rows, expanded once (as the core's, errors.c). */
static const mp_code_row rows[] = {
#define MP__PROW(e, name, exit, reg, http, text) {name, text, exit, reg, http},
    MP_PROTO_ERRORS(MP__PROW)
#undef MP__PROW
};

static const mp_code_row *row(int code)
{
    return code > MP_PROTO_FIRST && code < MP_PROTO_LAST ? &rows[code - MP_PROTO_FIRST - 1] : NULL;
}

int mp_proto_code_exit(int code)
{
    return row(code) ? row(code)->exit : mp_code_exit(code);
}

int mp_proto_code_register(int code)
{
    return row(code) ? row(code)->reg : mp_code_register(code);
}

int mp_proto_code_http(int code)
{
    return row(code) ? row(code)->http : mp_code_http(code);
}

const char *mp_proto_code_name(int code)
{
    return row(code) ? row(code)->name : mp_code_name(code);
}

const char *mp_proto_strerror(int code)
{
    return row(code) ? row(code)->text : mp_strerror(code);
}

int mp_proto_code_of(const char *name)
{
    for (int k = 0; k < MP__NCODES; k++)
        if (!strcmp(mp_code_name(k), name)) return k;
    for (int k = MP_PROTO_FIRST + 1; k < MP_PROTO_LAST; k++)
        if (!strcmp(row(k)->name, name)) return k;
    return -1;
}
