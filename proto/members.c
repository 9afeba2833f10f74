/*
 * members.c - a whole part's members of a request (members.h).
 */
#include "members.h"

#include "jsonmem.h"

static const mp_param_info rows[] = {
#define ROW(name, field, arg, type, lo, hi, bounds, def, unit, help) {name, arg, type, lo, hi, bounds, def, unit, help},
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

int mp_proto_member_index(const char *name)
{
    const mp_param_info *r = mp_proto_member(name);
    return r ? (int)(r - rows) : -1;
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

/* Field k of m (the table's order). */
static double *field(mp_proto_members *m, size_t k)
{
    size_t i = 0;
#define FIELD(name, f, arg, type, lo, hi, bounds, def, unit, help) \
    if (i++ == k) return &m->f;
    MP_PROTO_MEMBERS(FIELD)
#undef FIELD
    return NULL;
}

void mp_proto_members_init(mp_proto_members *m)
{
    for (size_t k = 0; k < mp_proto_member_count(); k++) *field(m, k) = rows[k].def;
    m->given = 0;
}

void mp_proto_members_set(mp_proto_members *m, size_t k, double v)
{
    double *f = field(m, k);
    if (!f) return;
    *f = v;
    m->given |= 1u << k;
}

int mp_proto_members_given(const mp_proto_members *m, const char *name)
{
    const mp_param_info *r = mp_proto_member(name);
    return r && (m->given >> (size_t)(r - rows) & 1u);
}

json_t *mp_proto_members_json(const mp_proto_members *m)
{
    unsigned long failures = mp_proto__json_failures();
    json_t *o = json_object();
    for (size_t k = 0; o && k < mp_proto_member_count(); k++) {
        if (!(m->given >> k & 1u)) continue;
        double v = *field((mp_proto_members *)m, k);
        char word[32];
        json_t *j;
        if (rows[k].type == MP_PARAM_WORD) mp_param_word_at(&rows[k], (int)v, word, sizeof word), j = json_string(word);
        else if (rows[k].type == MP_PARAM_FLAG) j = json_boolean(v != 0);
        else if (rows[k].type == MP_PARAM_INT) j = json_integer((json_int_t)v);
        else j = json_real(v);
        json_object_set_new(o, rows[k].name, j);
    }
    if (o && mp_proto__json_failures() != failures) json_decref(o), o = NULL;
    return o;
}

void mp_proto_print_beads(mp_params *p, double layer_height)
{
    if (layer_height > 0 && layer_height <= MP_PROTO_MAX_BEAD * p->robot.line && p->robot.height == MP_ROBOT_HEIGHT)
        p->robot.height = layer_height;
}
