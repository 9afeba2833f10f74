/*
 * params.c - the parameters' table (MP_PARAMS in medialpart.h): the
 * defaults, the checks, and the rows as data for the protocol and the
 * command line to read, write and document every parameter from.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"
#include "medialpart.h"

static const mp_param_info rows[] = {
#define ROW(name, arg, type, field, lo, hi, bounds, def, unit, help) {name, arg, type, lo, hi, bounds, def, unit, help},
    MP_PARAMS(ROW)
#undef ROW
};
#define NROWS (sizeof rows / sizeof *rows)

size_t mp_param_count(void)
{
    return NROWS;
}

const mp_param_info *mp_param_at(size_t k)
{
    return k < NROWS ? &rows[k] : NULL;
}

const mp_param_info *mp_param_find(const mp_param_info *table, size_t n, const char *name)
{
    for (size_t k = 0; k < n; k++)
        if (!strcmp(table[k].name, name)) return &table[k];
    return NULL;
}

size_t mp_param_distance(const char *a, const char *b)
{
    size_t n = strlen(b), row[64];
    if (n >= 64 || strlen(a) >= 64) return 99;
    for (size_t j = 0; j <= n; j++) row[j] = j;
    for (size_t i = 1; a[i - 1]; i++) {
        size_t diag = row[0];
        row[0] = i;
        for (size_t j = 1; j <= n; j++) {
            size_t up = row[j], best = diag + (a[i - 1] != b[j - 1]);
            if (up + 1 < best) best = up + 1;
            if (row[j - 1] + 1 < best) best = row[j - 1] + 1;
            diag = up, row[j] = best;
        }
    }
    return row[n];
}

const mp_param_info *mp_param_near(const mp_param_info *table, size_t n, const char *prefix, const char *name)
{
    const mp_param_info *near = NULL;
    size_t best = 3, lp = strlen(prefix);
    for (size_t k = 0; k < n; k++) {
        if (strncmp(table[k].name, prefix, lp)) continue;
        size_t d = mp_param_distance(name, table[k].name + lp);
        if (d < best || (d == best && near && strlen(table[k].name) < strlen(near->name))) best = d, near = &table[k];
    }
    return near;
}

int mp_param_index(const char *name)
{
    const mp_param_info *r = mp_param_find(rows, NROWS, name);
    return r ? (int)(r - rows) : -1;
}

double mp_param_get(const mp_params *p, size_t k)
{
    size_t i = 0;
#define GET(name, arg, type, field, lo, hi, bounds, def, unit, help) \
    if (i++ == k) return (double)p->field;
    MP_PARAMS(GET)
#undef GET
    return NAN;
}

void mp_param_set(mp_params *p, size_t k, double v)
{
    size_t i = 0;
#define SET(name, arg, type, field, lo, hi, bounds, def, unit, help) \
    if (i++ == k) {                                                  \
        p->field = v; /* (the field's type) */                       \
        return;                                                      \
    }
    MP_PARAMS(SET)
#undef SET
}

/* The number of words of a word row, and the i-th's extent. */
static size_t words(const mp_param_info *r, int i, const char **at)
{
    const char *w = r->unit;
    for (int k = 0; k < i && *w; k++) w += strcspn(w, "|") + (w[strcspn(w, "|")] == '|');
    *at = w;
    return strcspn(w, "|");
}

int mp_param_word(const mp_param_info *r, const char *word)
{
    const char *at;
    for (int i = 0; r && r->type == MP_PARAM_WORD; i++) {
        size_t n = words(r, i, &at);
        if (n == 0) break;
        if (strlen(word) == n && !strncmp(word, at, n)) return i;
    }
    return -1;
}

void mp_param_word_at(const mp_param_info *r, int i, char *buf, size_t n)
{
    const char *at = "";
    size_t len = r && r->type == MP_PARAM_WORD && i >= 0 ? words(r, i, &at) : 0;
    snprintf(buf, n, "%.*s", (int)len, at);
}

void mp_param_number(double v, char *buf, size_t n)
{
    if (v == floor(v) && fabs(v) < 1e6) {
        snprintf(buf, n, "%.0f", v);
        return;
    }
    for (int digits = 1; digits <= 17; digits++) { /* the shortest that reads back as v */
        snprintf(buf, n, "%.*g", digits, v);
        if (strtod(buf, NULL) == v) return;
    }
}

void mp_param_describe(const mp_param_info *r, char *buf, size_t n)
{
    if (!r) {
        snprintf(buf, n, "nothing");
        return;
    }
    if (r->type == MP_PARAM_FLAG) {
        snprintf(buf, n, "true or false");
        return;
    }
    if (r->type == MP_PARAM_WORD) {
        size_t len = 0;
        char w[32];
        for (int i = 0; i <= (int)r->hi && len < n; i++) {
            mp_param_word_at(r, i, w, sizeof w);
            len += (size_t)snprintf(buf + len, n - len, "%s'%s'", i == 0 ? "" : i == (int)r->hi ? " or " : ", ", w);
        }
        return;
    }
    char lo[32], hi[32];
    mp_param_number(r->lo, lo, sizeof lo);
    mp_param_number(r->hi, hi, sizeof hi);
    snprintf(buf, n, "%s in %c%s, %s%c%s%s%s", r->type == MP_PARAM_REAL ? "a number" : "an integer",
             r->bounds & MP_PARAM_OPEN_LO ? '(' : '[', lo, hi, r->bounds & MP_PARAM_OPEN_HI ? ')' : ']',
             *r->unit ? " " : "", r->unit, r->bounds & MP_PARAM_NONE0 ? ", or 0" : "");
}

int mp_param_check(const mp_param_info *r, double v, mp_error *err)
{
    if (!r) return mp__seterr(err, MP_EPARAM, "no such parameter");
    int whole = r->type != MP_PARAM_REAL;
    int in = v >= r->lo && v <= r->hi && (!(r->bounds & MP_PARAM_OPEN_LO) || v > r->lo) &&
             (!(r->bounds & MP_PARAM_OPEN_HI) || v < r->hi);
    if ((in || (v == 0 && (r->bounds & MP_PARAM_NONE0))) && (!whole || v == floor(v))) return MP_OK;
    char what[160];
    mp_param_describe(r, what, sizeof what);
    return mp__seterr(err, MP_EPARAM, "%s must be %s, got %.17g", r->name, what, v);
}

void mp_params_init(mp_params *p)
{
    memset(p, 0, sizeof *p);
#define INIT(name, arg, type, field, lo, hi, bounds, def, unit, help) p->field = def;
    MP_PARAMS(INIT)
#undef INIT
}

int mp_params_check(const mp_params *p, mp_error *err)
{
    for (size_t k = 0; k < NROWS; k++) {
        if (p->spacing > 0 && !strcmp(rows[k].name, "samples")) continue; /* unused then */
        int rc = mp_param_check(&rows[k], mp_param_get(p, k), err);
        if (rc != MP_OK) return rc;
    }
    if (p->nbases > MP_MAX_ROBOTS || (p->nbases && !p->bases))
        return mp__seterr(err, MP_EPARAM, "bases: at most %d, and given when counted (got %zu)", MP_MAX_ROBOTS, p->nbases);
    for (size_t k = 0; k < p->nbases; k++)
        if (!isfinite(p->bases[k].x) || !isfinite(p->bases[k].y) || fabs(p->bases[k].x) > MP_MAX_COORD ||
            fabs(p->bases[k].y) > MP_MAX_COORD)
            return mp__seterr(err, MP_EPARAM, "bases[%zu]: (%g, %g) is not a point within %g mm", k, p->bases[k].x,
                              p->bases[k].y, MP_MAX_COORD);
    for (size_t k = 0; k < p->nbases; k++) /* (two bodies cannot stand closer) */
        for (size_t j = k + 1; j < p->nbases; j++) {
            double d = hypot(p->bases[k].x - p->bases[j].x, p->bases[k].y - p->bases[j].y);
            if (d < p->robot.base_spacing)
                return mp__seterr(err, MP_EPARAM, "bases[%zu] and bases[%zu] are %g mm apart; robot.base_spacing is %g mm "
                                  "(the bases' bodies would collide: move them apart, or give the arm's own spacing)",
                                  k, j, d, p->robot.base_spacing);
        }
    return MP_OK;
}
