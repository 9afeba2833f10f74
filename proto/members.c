/*
 * members.c - a whole part's members of a request (members.h).
 */
#include "members.h"

static const mp_param_info rows[] = {
#define ROW(name, arg, type, lo, hi, bounds, def, unit, help) {name, arg, type, lo, hi, bounds, def, unit, help},
    MP_PROTO_MEMBERS(ROW)
#undef ROW
};

size_t mp_proto_member_count(void)
{
    return sizeof rows / sizeof *rows;
}

const mp_param_info *mp_proto_member_at(size_t k)
{
    return k < mp_proto_member_count() ? &rows[k] : NULL;
}

const mp_param_info *mp_proto_member(const char *name)
{
    return mp_param_find(rows, mp_proto_member_count(), name);
}

int mp_proto_param_read(const mp_param_info *r, const char *where, const json_t *j, int code, double *v, mp_error *err)
{
    double d = json_number_value(j);
    int ok = json_is_number(j);
    if (json_is_null(j) && (r->bounds & MP_PARAM_NONE0)) d = 0, ok = 1;
    else if (r->type == MP_PARAM_FLAG) d = json_is_true(j), ok = json_is_boolean(j);
    else if (r->type == MP_PARAM_WORD) d = json_is_string(j) ? mp_param_word(r, json_string_value(j)) : -1, ok = d >= 0;
    mp_error why;
    if (ok && mp_param_check(r, d, &why) == MP_OK) {
        *v = d;
        return MP_OK;
    }
    char what[160];
    mp_param_describe(r, what, sizeof what);
    return mp_error_set(err, code, "%s: expected %s", where, what);
}

int mp_proto_member_read(const json_t *doc, const char *name, int code, double *v, mp_error *err)
{
    return mp_proto_member_value(name, json_object_get(doc, name), code, v, err);
}

int mp_proto_member_value(const char *name, const json_t *j, int code, double *v, mp_error *err)
{
    const mp_param_info *row = mp_proto_member(name);
    *v = row ? row->def : 0;
    if (!row || !j) return 0;
    return mp_proto_param_read(row, name, j, code, v, err) == MP_OK ? 1 : -1;
}

void mp_proto_print_beads(mp_params *p, double layer_height)
{
    if (layer_height > 0 && layer_height <= MP_PROTO_MAX_BEAD * p->robot.line && p->robot.height == MP_ROBOT_HEIGHT)
        p->robot.height = layer_height;
}
