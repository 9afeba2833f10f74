/*
 * gcode.c - a layer's programs, one per robot (medialpart.h, mp_gcode_*).
 *
 * Each robot's tasks are laid as toolpaths (toolpath.h) and run in the
 * order of the schedule's start times.  The schedule was made with task
 * times by share; the toolpaths' own times differ, so the programs are
 * timed again: a task starts once its robot is free and once every task of
 * another robot that the schedule ended before it started has ended.  The
 * order of every pair of tasks that did not run at once is kept, so two
 * tasks that run at once in the programs ran at once in the schedule: they
 * are at least the clearance apart.  A robot that must wait goes to its
 * park (its base; without bases its site pushed out from its cell by the
 * clearance), dwells (G4) and comes back.  Times are counted from the
 * program text itself (coordinates as printed, feeds in mm/min, dwells in
 * whole ms), as a reader of it counts them.
 */
#include "medialpart.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cells.h"
#include "errors.h"
#include "toolpath.h"
#include "validate.h"

#define MP_GCODE_SHORT 2.0 /* mm: shorter travel is not retracted (PrusaSlicer's retract_before_travel) */

typedef struct text {
    char *s;
    size_t n, cap;
    int bad; /* out of memory */
} text;

/* Room in t for n more bytes and a NUL: 0, or -1 (t->bad set). */
static int room(text *t, size_t n)
{
    if (t->bad) return -1;
    if (t->s && t->n + n < t->cap) return 0;
    size_t cap = t->cap ? t->cap : 4096;
    while (cap <= t->n + n) cap *= 2;
    char *s = realloc(t->s, cap);
    if (!s) {
        t->bad = 1;
        return -1;
    }
    t->s = s, t->cap = cap;
    return 0;
}

static void put(text *t, const char *fmt, ...)
{
    va_list ap;
    for (int pass = 0; pass < 2 && !t->bad; pass++) {
        va_start(ap, fmt);
        int k = vsnprintf(t->s ? t->s + t->n : NULL, t->s ? t->cap - t->n : 0, fmt, ap);
        va_end(ap);
        if (k < 0) {
            t->bad = 1;
            return;
        }
        if (t->s && t->n + (size_t)k < t->cap) {
            t->n += (size_t)k;
            return;
        }
        room(t, (size_t)k);
    }
}

/* Appends the n bytes of b (the moves' fast path: no format to parse). */
static void put_bytes(text *t, const char *b, size_t n)
{
    if (room(t, n)) return;
    memcpy(t->s + t->n, b, n);
    t->n += n;
    t->s[t->n] = 0;
}

/* " W" and v with `places` decimals at *at in b, as printf's "%.Nf"
 * prints a value already rounded to them (a minus sign for any v with
 * its sign bit set, -0 too). */
static void word(char *b, size_t *at, char w, double v, int places)
{
    static const double scale[] = {1, 10, 100, 1000, 10000, 100000};
    char digits[32];
    long long q = llround(fabs(v) * scale[places]);
    int n = 0;
    do digits[n++] = (char)('0' + q % 10), q /= 10;
    while (q || n <= places);
    b[(*at)++] = ' ', b[(*at)++] = w;
    if (signbit(v)) b[(*at)++] = '-';
    while (n > 0) {
        if (n == places) b[(*at)++] = '.';
        b[(*at)++] = digits[--n];
    }
}

/* One robot's program as it is written: where the nozzle is and when. */
typedef struct prog {
    text out;
    double x, y, z;  /* as printed (rnd(): to the micrometre) */
    double clock;    /* s since the layer's SYNC */
    mp_pt park, org; /* its park; the frame's origin (0, 0 or its base) */
    int parked;
} prog;

static double rnd(double v)
{
    return round(v * 1000) / 1000;
}

/* A feed of f mm/s as printed (whole mm/min), in mm/s. */
static double feed(double f)
{
    return round(f * 60) / 60;
}

/* Filament mm as printed (5 decimals). */
static double rnd_e(double e)
{
    return round(e * 100000) / 100000;
}

/* A layer's start in t: in the robot frame the ORIGIN (org, the robot's
 * base, in the cell's frame), the move to the park when there is one (as
 * the G-code prints it), the SYNC barrier and the layer's z. */
static void layer_start(text *t, const mp_pt *park, mp_pt org, const mp_gcode_opts *o, double travel)
{
    if (o->robot_frame && park) put(t, "; ORIGIN = %.3f, %.3f\n", org.x, org.y);
    if (park)
        put(t, "G0 X%.3f Y%.3f Z%.3f F%.0f\n", rnd(park->x) - org.x, rnd(park->y) - org.y, rnd(o->z + o->hop),
            round(travel * 60));
    put(t, "; SYNC layer %d\n; LAYER_Z = %.3f\n", o->layer, o->z);
}

/* A move to (x, y, z) at f mm/s with e mm of filament (relative): printed
 * and timed as a reader times it. */
static void move(prog *p, const char *g, double x, double y, double z, double e, double f)
{
    x = rnd(x), y = rnd(y), z = rnd(z), e = rnd_e(e);
    double F = feed(f), d = sqrt((x - p->x) * (x - p->x) + (y - p->y) * (y - p->y) + (z - p->z) * (z - p->z));
    if (d == 0 && e == 0) return;
    char line[160];
    size_t at = 0;
    line[at++] = g[0], line[at++] = g[1];
    if (x != p->x) word(line, &at, 'X', x - p->org.x, 3);
    if (y != p->y) word(line, &at, 'Y', y - p->org.y, 3);
    if (z != p->z) word(line, &at, 'Z', z, 3);
    if (e != 0) word(line, &at, 'E', e, 5);
    word(line, &at, 'F', F * 60, 0);
    line[at++] = '\n';
    put_bytes(&p->out, line, at);
    p->clock += (d > 0 ? d : fabs(e)) / F;
    p->x = x, p->y = y, p->z = z;
}

static void dwell(prog *p, double s)
{
    double ms = ceil(s * 1000);
    if (ms <= 0) return;
    put(&p->out, "G4 P%.0f\n", ms);
    p->clock += ms / 1000;
}

typedef struct run {
    const mp_result *r;
    const mp_gcode_opts *o;
    const mp_robot *rb;
    double e_per_mm; /* filament per mm of bead */
} run;

/* Retract and hop: the nozzle off the layer. */
static void lift(const run *u, prog *p)
{
    move(p, "G1", p->x, p->y, p->z, -u->o->retract, u->o->retract_speed);
    move(p, "G0", p->x, p->y, u->o->z + u->o->hop, 0, u->rb->travel);
}

/* Down and prime: the nozzle back on the layer. */
static void lower(const run *u, prog *p)
{
    move(p, "G0", p->x, p->y, u->o->z, 0, u->rb->travel);
    move(p, "G1", p->x, p->y, p->z, u->o->retract, u->o->retract_speed);
}

/* Travel to (x, y): lifted, but a move under MP_GCODE_SHORT mm goes
 * straight. */
static void travel(const run *u, prog *p, mp_pt to)
{
    double d = mp__len(rnd(to.x) - p->x, rnd(to.y) - p->y);
    if (d == 0) return;
    if (d >= MP_GCODE_SHORT) lift(u, p);
    move(p, "G0", to.x, to.y, p->z, 0, u->rb->travel);
    if (d >= MP_GCODE_SHORT) lower(u, p);
}

static void go_park(const run *u, prog *p)
{
    if (p->parked) return;
    lift(u, p);
    move(p, "G0", p->park.x, p->park.y, p->z, 0, u->rb->travel);
    p->parked = 1;
}

static void unpark(const run *u, prog *p, mp_pt to)
{
    move(p, "G0", to.x, to.y, p->z, 0, u->rb->travel);
    lower(u, p);
    p->parked = 0;
}

/* The time from where p is (parked: lifted) to printing at `to`, as
 * move() counts travel(), or unpark() from the park. */
static double reach_time(const run *u, const prog *p, mp_pt to)
{
    double F = feed(u->rb->travel), d = mp__len(rnd(to.x) - p->x, rnd(to.y) - p->y);
    double hop = (rnd(u->o->z + u->o->hop) - rnd(u->o->z)) / F, prime = rnd_e(u->o->retract) / feed(u->o->retract_speed);
    if (p->parked) return d / F + hop + prime;
    if (d < MP_GCODE_SHORT) return d / F;
    return prime + hop + d / F + hop + prime;
}

/* The moves of tp. */
static void print_path(const run *u, prog *p, const mp__toolpath *tp)
{
    for (size_t i = 0; i < tp->n; i++) {
        mp_pt q = tp->m[i].to;
        if (!tp->m[i].print) {
            travel(u, p, q);
            continue;
        }
        double d = mp__len(rnd(q.x) - p->x, rnd(q.y) - p->y);
        move(p, "G1", q.x, q.y, p->z, d * u->e_per_mm, u->rb->speed);
    }
}

/* Where robot k parks (see the contract). */
static mp_pt park_of(const mp_result *r, size_t k)
{
    const mp_cell *c = &r->cells[k];
    if (r->bases || c->npolys == 0 || c->polys[0].nrings == 0) return c->from;
    const mp_cell_ring *ring = &c->polys[0].rings[0];
    mp_pt m = {0, 0};
    for (size_t i = 0; i < ring->n; i++) m.x += ring->pts[i].x / (double)ring->n, m.y += ring->pts[i].y / (double)ring->n;
    double dx = c->from.x - m.x, dy = c->from.y - m.y, l = mp__len(dx, dy), d = fmax(r->params.robot.clearance, 10);
    return l > 0 ? (mp_pt){c->from.x + dx / l * d, c->from.y + dy / l * d} : c->from;
}

/* Task order: by start, then robot (an insertion sort: tasks are few). */
static void order_tasks(const mp_schedule *s, size_t *ord)
{
    for (size_t i = 0; i < s->ntasks; i++) ord[i] = i;
    for (size_t i = 1; i < s->ntasks; i++)
        for (size_t j = i; j > 0; j--) {
            const mp_task *a = &s->tasks[ord[j - 1]], *b = &s->tasks[ord[j]];
            if (a->start_s < b->start_s || (a->start_s == b->start_s && a->robot <= b->robot)) break;
            size_t t = ord[j];
            ord[j] = ord[j - 1], ord[j - 1] = t;
        }
}

/* Task i of robot k: when it may start (the tasks the schedule ended
 * before it, of other robots, ended), its toolpath, the wait at the park. */
static int run_task(const run *u, prog *pg, mp__toolpath_cell **tc, const size_t *ord, size_t at, double *end,
                    mp_error *err)
{
    const mp_schedule *s = &u->r->schedule;
    const mp_task *t = &s->tasks[ord[at]];
    size_t k = mp__cell_of(u->r, t->robot);
    prog *p = &pg[k];
    double need = 0;
    for (size_t b = 0; b < at; b++) {
        const mp_task *q = &s->tasks[ord[b]];
        if (q->robot != t->robot && q->end_s <= t->start_s + 1e-9) need = fmax(need, end[ord[b]]);
    }
    mp__toolpath tp = {0};
    int rc = mp__toolpath_zone(tc[k], t->polys, t->npolys, &tp, err);
    if (rc == MP_OK && tp.n > 0) {
        mp_pt first = tp.m[0].to;
        if (p->parked || need > p->clock + reach_time(u, p, first)) {
            go_park(u, p);
            dwell(p, need - p->clock - reach_time(u, p, first));
            unpark(u, p, first);
        }
        if (t->border)
            put(&p->out, "; TASK border near robot %zu, scheduled %.3f-%.3f s, starts %.3f s\n", t->near, t->start_s,
                t->end_s, p->clock);
        else
            put(&p->out, "; TASK safe, scheduled %.3f-%.3f s, starts %.3f s\n", t->start_s, t->end_s, p->clock);
        print_path(u, p, &tp);
    }
    end[ord[at]] = p->clock;
    mp__toolpath_free(&tp);
    return rc;
}

/* The cells as one task each (no schedule: no clearance). */
static int lay_all(const run *u, prog *pg, mp__toolpath_cell **tc, mp_error *err)
{
    int rc = MP_OK;
    for (size_t k = 0; k < (size_t)u->r->robots && rc == MP_OK; k++) {
        const mp_cell *c = &u->r->cells[k];
        mp__toolpath tp = {0};
        for (size_t q = 0; q < c->npolys && rc == MP_OK; q++) rc = mp__toolpath_zone(tc[k], &c->polys[q], 1, &tp, err);
        for (size_t q = 0; q < c->nislands && rc == MP_OK; q++) rc = mp__toolpath_zone(tc[k], &c->islands[q].poly, 1, &tp, err);
        if (rc == MP_OK && tp.n) unpark(u, &pg[k], tp.m[0].to), print_path(u, &pg[k], &tp);
        mp__toolpath_free(&tp);
    }
    return rc;
}

static int lay_layer(const run *u, prog *pg, mp_error *err)
{
    size_t n = (size_t)u->r->robots, nt = u->r->schedule.ntasks;
    mp__toolpath_cell **tc = calloc(n ? n : 1, sizeof *tc);
    size_t *ord = malloc(sizeof *ord * (nt ? nt : 1));
    double *end = calloc(nt ? nt : 1, sizeof *end);
    mp_geom_polys lay = {0};
    int rc = tc && ord && end ? MP_OK : mp__seterr(err, MP_ENOMEM, "out of memory writing G-code");
    int seams = u->rb->seam_overlap > 0 && n >= 2;
    if (rc == MP_OK && seams && mp__toolpath_layer(u->r, &lay)) rc = mp__seterr(err, MP_ENOMEM, "out of memory writing G-code");
    for (size_t k = 0; k < n && rc == MP_OK; k++)
        rc = mp__toolpath_cell_create(u->rb, &u->r->cells[k], u->o->layer, seams ? &lay : NULL, &tc[k], err);
    mp__toolpath_layer_free(&lay);
    int by_task = nt > 0 && u->r->schedule.method && strcmp(u->r->schedule.method, "none") != 0;
    if (rc == MP_OK && by_task) order_tasks(&u->r->schedule, ord);
    for (size_t i = 0; rc == MP_OK && by_task && i < nt; i++) rc = run_task(u, pg, tc, ord, i, end, err);
    if (rc == MP_OK && !by_task) rc = lay_all(u, pg, tc, err);
    for (size_t k = 0; tc && k < n; k++) mp__toolpath_cell_free(tc[k]);
    free(tc), free(ord), free(end);
    return rc;
}

int mp_gcode_layer(const mp_result *r, const mp_gcode_opts *o, char **out, double *makespan_s, mp_error *err)
{
    size_t n = (size_t)r->robots;
    const mp_robot *rb = &r->params.robot;
    double area = rb->height * (rb->line - rb->height * (1 - MP_PI / 4)), fil = MP_PI * o->filament * o->filament / 4;
    run u = {r, o, rb, area / fil};
    prog *pg = calloc(n ? n : 1, sizeof *pg);
    for (size_t k = 0; k < n; k++) out[k] = NULL;
    if (!pg) return mp__seterr(err, MP_ENOMEM, "out of memory writing G-code");
    for (size_t k = 0; k < n; k++) {
        prog *p = &pg[k];
        p->park = park_of(r, k);
        p->org = o->robot_frame ? (mp_pt){rnd(r->cells[k].from.x), rnd(r->cells[k].from.y)} : (mp_pt){0, 0};
        p->x = rnd(p->park.x), p->y = rnd(p->park.y), p->z = rnd(o->z + o->hop), p->parked = 1;
        layer_start(&p->out, &p->park, p->org, o, rb->travel);
    }
    int rc = lay_layer(&u, pg, err);
    double span = 0;
    for (size_t k = 0; k < n; k++) {
        span = fmax(span, pg[k].clock);
        go_park(&u, &pg[k]);
        if (pg[k].out.bad && rc == MP_OK) rc = mp__seterr(err, MP_ENOMEM, "out of memory writing G-code");
    }
    for (size_t k = 0; k < n; k++) {
        if (rc == MP_OK) out[k] = pg[k].out.s;
        else free(pg[k].out.s);
    }
    free(pg);
    if (makespan_s) *makespan_s = span;
    return rc;
}

int mp_gcode_idle(const mp_params *p, const mp_pt *park, const mp_gcode_opts *o, char **out, mp_error *err)
{
    text t = {0};
    mp_pt org = park && o->robot_frame ? (mp_pt){rnd(park->x), rnd(park->y)} : (mp_pt){0, 0};
    layer_start(&t, park, org, o, p->robot.travel);
    put(&t, "; idle: no cell on this layer\n");
    *out = t.bad ? NULL : t.s;
    if (t.bad) free(t.s);
    return t.bad ? mp__seterr(err, MP_ENOMEM, "out of memory writing G-code") : MP_OK;
}

int mp_gcode_team(const mp_result *r, const mp_gcode_opts *o, size_t team, const mp_pt *bases, char **out, mp_error *err)
{
    size_t n = (size_t)r->robots;
    char **by_cell = calloc(n ? n : 1, sizeof *by_cell);
    for (size_t id = 0; id < team; id++) out[id] = NULL;
    if (!by_cell) return mp__seterr(err, MP_ENOMEM, "out of memory writing G-code");
    int rc = mp_gcode_layer(r, o, by_cell, NULL, err);
    for (size_t k = 0; k < n; k++) {
        size_t id = r->cells[k].robot;
        if (rc == MP_OK && id >= team)
            rc = mp__seterr(err, MP_EPARAM, "robot %zu has a cell but the team is %zu robots (0 .. %zu)", id, team, team - 1);
        if (rc == MP_OK) out[id] = by_cell[k], by_cell[k] = NULL;
        free(by_cell[k]);
    }
    free(by_cell);
    for (size_t id = 0; rc == MP_OK && id < team; id++)
        if (!out[id]) rc = mp_gcode_idle(&r->params, bases ? &bases[id] : NULL, o, &out[id], err);
    for (size_t id = 0; rc != MP_OK && id < team; id++) free(out[id]), out[id] = NULL;
    return rc;
}

mp_gcode_opts mp_gcode_defaults(int layer, double z)
{
    return (mp_gcode_opts){layer, z, MP_GCODE_FILAMENT, MP_GCODE_RETRACT, MP_GCODE_RETRACT_SPEED, MP_GCODE_HOP, 0};
}

int mp_gcode_header(const mp_params *p, size_t robot, const mp_pt *base, const mp_gcode_opts *o, char **out, mp_error *err)
{
    text t = {0};
    const mp_robot *rb = &p->robot;
    put(&t, "; generated by medialpart %s\n; robot = %zu\n", MP_VERSION, robot);
    if (base) put(&t, "; base = %.3f, %.3f\n", base->x, base->y);
    else put(&t, "; base = mobile (where it stands on each layer: the ORIGIN lines in the robot frame)\n");
    put(&t, "; frame = %s\n", o->robot_frame ? "robot" : "cell");
    put(&t, "; layer_height = %g\n; extrusion_width = %g\n; filament_diameter = %g\n; perimeters = %d\n", rb->height,
        rb->line, o->filament, rb->walls);
    put(&t, "; fill_density = %g%%\n; perimeter_speed = %g\n; travel_speed = %g\n; retract_length = %g\n", rb->infill * 100,
        rb->speed, rb->travel, o->retract);
    put(&t, "; retract_speed = %g\n; retract_lift = %g\n; clearance = %g\n", o->retract_speed, o->hop, rb->clearance);
    put(&t, "G21 ; millimetres\nG90 ; absolute XYZ\nM83 ; relative E\n");
    *out = t.bad ? NULL : t.s;
    if (t.bad) free(t.s);
    return t.bad ? mp__seterr(err, MP_ENOMEM, "out of memory writing G-code") : MP_OK;
}
