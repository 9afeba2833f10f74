/*
 * plan.c - a whole part planned: count, pass 1, the team, pass 2, ids
 * along z, the summary (plan.h).
 *
 * The plan is a small state machine: mp_plan_next hands out the current
 * stage's next batch (a wave: the w-th layer of every run), mp_plan_step
 * takes its outcomes; the stages change in mp_plan_next once a stage has
 * no batch left.  Layers live in lay[]: the current result (text and
 * read back) and, during pass 2, the pass-1 one it may fall back to.
 */
#include "plan.h"

#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bases.h"
#include "codes.h"
#include "incident.h"
#include "jsonmem.h"
#include "part.h"
#include "request.h"
#include "result.h"
#include "team.h"
#include "threemf.h"

enum { COUNT, PASS1, EVAL, PASS2, FOLLOW, GCODE, DONE };

#define EVAL_LAYERS 24 /* layers a team size is planned on to weigh it (EVAL) */
#define GCODE_BATCH 32 /* layers of a GCODE batch: the text held past max_gcode_bytes is at most a batch's */

typedef struct lay {
    mp_plan_layer l;
    int count;                /* the geometry's N (0: not counted) */
    int wanted;               /* pass 1's robots (N, and any added for reach) */
    int plan;                 /* pass 2's count (0: pass 1's stays) */
    int code;
    char msg[512];
    char *text;               /* the result JSON */
    mp_result *r;             /* ... read back */
    char *first_text;         /* pass 1's, while pass 2 decides */
    mp_result *first_r;
    char **gcode;             /* the team's programs of the layer (GCODE) */
} lay;

struct mp_plan {
    lay *L;
    size_t n;
    mp_plan_options o;
    size_t *start, nruns, longest; /* run r: layers [start[r], start[r + 1]) */
    int stage;
    size_t wave;
    int issued;               /* COUNT, FOLLOW: the batch was handed out */
    mp_plan_task *tasks;
    size_t ntasks;
    size_t done, total;       /* tasks of the stage */
    int cap;                  /* pass 1's cap on robots (0: none) */
    int team, recommended, most;
    const char *source;
    double *curve;
    size_t smoothed;
    double makespan, utilisation;
    size_t failed, planned, unreachable;
    int oom;                  /* memory ran out where the plan itself is made: it is not the plan */
    int fail_code;            /* ... or a team size could not be weighed (busy, canceled, ...) */
    char fail_msg[600];
    int fixed;                /* the team stands on bases planned once for the part (not robot.mobile) */
    mp__footprint foot;       /* ... around the footprint */
    int fits;                 /* the most bases that fit (0: not fixed) */
    mp_pt *bases;             /* the team's (team entries), once planned */
    /* EVAL: the team curve from plans made for each team size on a sample
     * of the layers (fixed bases: their schedules pay for the borders) */
    size_t sample[EVAL_LAYERS], nsample;
    int eval_most;            /* team sizes 1 .. eval_most */
    mp_pt *eval_bases;        /* eval_most x eval_most: size m's at (m - 1) * eval_most */
    double *eval_time;        /* eval_most x nsample: scheduled layer times (HUGE_VAL: failed) */
    /* GCODE: the programs, layer by layer */
    size_t gcode_team, gcode_next, gcode_bytes;
    char **gcode_heads;       /* each robot's head (gcode_team entries) */
    int gcode_code;
    char gcode_msg[700];
};

static int has_result(const lay *y)
{
    return y->code == MP_OK && y->r && y->r->robots > 0;
}

/* --- runs: sections compared by their corners ------------------------ */

/* The corners of ring r (points where it turns by more than eps, an area
 * against the box) into out; returns how many, and in *lo the lowest-
 * then-leftmost one's index, where a comparison starts: the same outline
 * whatever points along its edges the mesh had there. */
static size_t corners(const mp_ring_in *r, double eps, mp_pt *out, size_t *lo)
{
    size_t m = 0, n = r->n;
    if (n > 1 && r->pts[0].x == r->pts[n - 1].x && r->pts[0].y == r->pts[n - 1].y) n--; /* (a closing point) */
    for (size_t i = 0; i < n; i++) {
        mp_pt a = r->pts[(i + n - 1) % n], b = r->pts[i], c = r->pts[(i + 1) % n];
        double cross = (b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x);
        if (fabs(cross) > eps) out[m++] = b;
    }
    *lo = 0;
    for (size_t i = 1; i < m; i++)
        if (out[i].y < out[*lo].y || (out[i].y == out[*lo].y && out[i].x < out[*lo].x)) *lo = i;
    return m;
}

/* 1 when a and b are the same section: rings of the same corners, within
 * 1e-9 of the box's diagonal (a mesh cut at two heights through the same
 * prism gives the same outline, with other points along its edges); 0
 * when not, -1 when memory runs out. */
static int same_section(const mp_layer_in *a, const mp_layer_in *b)
{
    if (!a || !b || a->npolys != b->npolys || !a->npolys) return 0;
    double x0 = HUGE_VAL, y0 = HUGE_VAL, x1 = -HUGE_VAL, y1 = -HUGE_VAL;
    size_t most = 0;
    for (size_t p = 0; p < a->npolys; p++) {
        if (a->polys[p].nrings != b->polys[p].nrings) return 0;
        for (size_t r = 0; r < a->polys[p].nrings; r++) {
            const mp_ring_in *ra = &a->polys[p].rings[r], *rb = &b->polys[p].rings[r];
            most = ra->n > most ? ra->n : most;
            most = rb->n > most ? rb->n : most;
            for (size_t i = 0; i < ra->n; i++)
                x0 = fmin(x0, ra->pts[i].x), y0 = fmin(y0, ra->pts[i].y), x1 = fmax(x1, ra->pts[i].x), y1 = fmax(y1, ra->pts[i].y);
        }
    }
    double d = hypot(x1 - x0, y1 - y0), tol = 1e-9 * d;
    mp_pt *ca = malloc(sizeof *ca * most), *cb = malloc(sizeof *cb * most);
    if (!ca || !cb) {
        free(ca), free(cb);
        return -1;
    }
    int same = 1;
    for (size_t p = 0; same && p < a->npolys; p++)
        for (size_t r = 0; same && r < a->polys[p].nrings; r++) {
            size_t la, lb, na = corners(&a->polys[p].rings[r], tol * d, ca, &la), nb = corners(&b->polys[p].rings[r], tol * d, cb, &lb);
            same = na == nb;
            for (size_t i = 0; same && i < na; i++) {
                mp_pt u = ca[(la + i) % na], v = cb[(lb + i) % nb];
                same = fabs(u.x - v.x) <= tol && fabs(u.y - v.y) <= tol;
            }
        }
    free(ca), free(cb);
    return same;
}

/* The runs: a new one where MP_PLAN_RUN layers are behind the current
 * one's start and the section changes (coherent), else every layer alone. */
static int make_runs(mp_plan *p)
{
    p->start = malloc(sizeof *p->start * (p->n + 1));
    if (!p->start) return -1;
    size_t at = 0;
    for (size_t k = 0; k < p->n; k++) {
        int same = k && p->o.coherent && k - p->start[at - 1] >= MP_PLAN_RUN ? same_section(p->L[k].l.in, p->L[k - 1].l.in) : 1;
        if (same < 0) return -1;
        if (k == 0 || !p->o.coherent || !same) p->start[at++] = k;
    }
    p->nruns = at;
    p->start[at] = p->n;
    for (size_t r = 0; r < at; r++)
        if (p->start[r + 1] - p->start[r] > p->longest) p->longest = p->start[r + 1] - p->start[r];
    return 0;
}

/* --- life ------------------------------------------------------------ */

mp_plan_layer *mp_plan_part_layers(const mp_proto_request *r)
{
    const mp_proto_part *p = r->part;
    mp_plan_layer *l = calloc(p->nrows ? p->nrows : 1, sizeof *l);
    for (size_t k = 0; l && k < p->nrows; k++) {
        const mp_proto_row *w = &p->rows[k];
        l[k] = (mp_plan_layer){NULL, w->z, w->area, 1, w->regions, w->holes, w->decided ? w->code : MP_OK, "",
                               w->empty, w->gaps_closed, w->open_dropped, w->united, w->area_before};
        snprintf(l[k].msg, sizeof l[k].msg, "%s", w->msg);
    }
    for (size_t i = 0; l && i < r->nlayers; i++) l[p->job_row[i]].in = mp_proto_layer_view(r->layers[i]);
    return l;
}

static int plan_footprint(mp_plan *p, mp_error *err);

mp_plan *mp_plan_create(const mp_plan_layer *layers, size_t n, const mp_plan_options *o, mp_error *err)
{
    if (o->team > MP_MAX_ROBOTS) {
        mp_error_set(err, MP_EPARAM, "team: %d robots; at most %d", o->team, MP_MAX_ROBOTS);
        return NULL;
    }
    mp_plan *p = calloc(1, sizeof *p);
    if (p) p->L = calloc(n ? n : 1, sizeof *p->L), p->tasks = calloc(n ? n : 1, sizeof *p->tasks);
    if (!p || !p->L || !p->tasks) {
        if (p) free(p->L), free(p->tasks), free(p);
        mp_error_set(err, MP_ENOMEM, "out of memory planning %zu layers", n);
        return NULL;
    }
    p->n = n, p->o = *o;
    mp_params *q = &p->o.params;
    if (o->team > 0 && (q->max_robots == 0 || q->max_robots > o->team)) q->max_robots = o->team; /* (a team caps every layer) */
    for (size_t k = 0; k < n; k++) {
        p->L[k].l = layers[k];
        p->L[k].code = layers[k].code;
        snprintf(p->L[k].msg, sizeof p->L[k].msg, "%s", layers[k].msg);
        if (layers[k].in && !layers[k].in->npolys) p->L[k].l.in = NULL; /* (nothing to partition) */
    }
    if (make_runs(p)) {
        mp_plan_free(p);
        mp_error_set(err, MP_ENOMEM, "out of memory planning %zu layers", n);
        return NULL;
    }
    p->stage = o->team >= 0 && !q->nbases && q->robots == 0 ? COUNT : PASS1;
    if (o->team > 0) p->cap = o->team;
    if (plan_footprint(p, err)) {
        mp_plan_free(p);
        return NULL;
    }
    return p;
}

/* Fixed bases (not robot.mobile, no bases given, a team planned): the
 * footprint and how many bases fit around it; a team asked or robots
 * given past that are refused.  0, or -1 with err. */
static int plan_footprint(mp_plan *p, mp_error *err)
{
    const mp_params *q = &p->o.params;
    p->fixed = !q->robot.mobile && !q->nbases && p->o.team >= 0;
    if (!p->fixed) return 0;
    const mp_layer_in **in = malloc(sizeof *in * (p->n ? p->n : 1));
    for (size_t k = 0; in && k < p->n; k++) in[k] = p->L[k].l.in;
    int rc = in ? mp__footprint_build(in, p->n, q->robot.standoff, &p->foot) : -1;
    free(in);
    if (rc) return mp_error_set(err, MP_ENOMEM, "out of memory planning the bases"), -1;
    p->fits = mp__footprint_fits(&p->foot, q->robot.base_spacing, MP_MAX_ROBOTS);
    int want = p->o.team > 0 ? p->o.team : q->robots;
    if (!p->fits) p->fixed = 0; /* (no section: nothing to stand around) */
    else if (want > p->fits)
        return mp_error_set(err, MP_EPARAM, "%s %d: only %d bases fit around the part %g mm apart (robot.base_spacing), %g mm "
                            "outside its footprint (robot.standoff); a smaller team, other robots, or robot.mobile=1",
                            p->o.team > 0 ? "team" : "robots", want, p->fits, q->robot.base_spacing, q->robot.standoff), -1;
    return 0;
}

static void free_programs(char **g, size_t team)
{
    for (size_t id = 0; g && id < team; id++) free(g[id]);
    free(g);
}

static void clear_task(mp_plan_task *t)
{
    free(t->text);
    mp_result_free(t->r);
    free_programs(t->gcode, t->plan ? t->plan->gcode_team : 0);
    t->text = NULL, t->r = NULL, t->gcode = NULL;
}

void mp_plan_free(mp_plan *p)
{
    if (!p) return;
    for (size_t k = 0; k < p->n; k++) {
        free(p->L[k].text), free(p->L[k].first_text);
        mp_result_free(p->L[k].r), mp_result_free(p->L[k].first_r);
        free_programs(p->L[k].gcode, p->gcode_team);
    }
    free_programs(p->gcode_heads, p->gcode_team);
    for (size_t k = 0; k < p->ntasks; k++) clear_task(&p->tasks[k]);
    free(p->L), free(p->tasks), free(p->start), free(p->curve), free(p->bases), free(p->eval_bases), free(p->eval_time);
    mp__footprint_free(&p->foot);
    free(p);
}

/* --- tasks ----------------------------------------------------------- */

static mp_plan_task *add_task(mp_plan *p, mp_plan_kind kind, size_t k)
{
    mp_plan_task *t = &p->tasks[p->ntasks++];
    memset(t, 0, sizeof *t);
    t->kind = kind, t->layer = k, t->in = p->L[k].l.in, t->params = p->o.params, t->plan = p;
    t->params.seam_shift = k % 2 ? p->o.params.seam_stagger : 0; /* (odd layers: seams apart from the ones below) */
    return t;
}

int mp_plan_task_result(mp_plan_task *t, char *text)
{
    json_error_t je;
    int oom = !text;
    json_t *doc = text ? mp_proto_json_load(text, strlen(text), (size_t)-1, 0, 0, &je, &oom) : NULL;
    mp_error err = {0, ""};
    t->text = text;
    t->code = doc ? mp_proto_result_from_json(doc, &t->r, &err) : oom ? MP_ENOMEM : MP_EJSON;
    json_decref(doc);
    if (t->code != MP_OK) {
        snprintf(t->msg, sizeof t->msg, "%s", doc ? err.msg : oom ? "out of memory reading the result"
                                                              : "the result cannot be read");
        clear_task(t);
    }
    return t->code;
}

static int run_partition(mp_plan_task *t, const mp_ctx *ctx)
{
    mp_ctx c = {0};
    if (ctx) c = *ctx;
    c.warm = t->warm;
    mp_result *r = NULL;
    mp_error err = {0, ""};
    t->code = mp_partition(t->in, &t->params, &c, &r, &err);
    mp_proto_incident(t->in, &t->params, &err);
    if (t->code != MP_OK) {
        snprintf(t->msg, sizeof t->msg, "%s", err.msg);
        return t->code;
    }
    json_t *doc = mp_proto_result_json(r, MP_PROTO_NO_TIMING);
    char *text = doc ? mp_proto_dump(doc) : NULL;
    json_decref(doc);
    mp_result_free(r);
    return mp_plan_task_result(t, text);
}

static int run_follow(mp_plan *p);
static void run_gcode(mp_plan_task *t, const mp_ctx *ctx);

int mp_plan_task_run(mp_plan_task *t, const mp_ctx *ctx)
{
    mp_error err = {0, ""};
    t->code = MP_OK;
    if (t->kind == MP_PLAN_COUNT) {
        if ((t->code = mp_count(t->in, &t->params, ctx, &t->robots, &err)) != MP_OK)
            snprintf(t->msg, sizeof t->msg, "%s", err.msg);
    } else if (t->kind == MP_PLAN_PARTITION) {
        run_partition(t, ctx);
    } else if (t->kind == MP_PLAN_GCODE) {
        run_gcode(t, ctx);
    } else if (run_follow(t->plan)) {
        t->code = MP_ENOMEM, snprintf(t->msg, sizeof t->msg, "out of memory numbering the robots along z");
    }
    return t->code;
}

/* --- the stages ------------------------------------------------------ */

static int cmp_int(const void *a, const void *b)
{
    return *(const int *)a - *(const int *)b;
}

/* Pass 1's cap from the counts: min(the largest N, 2 x the median N,
 * max_robots, 1 / MP_PROTO_TEAM_KNEE) - the largest team under
 * consideration.  The last because the rule never recommends more: on
 * the curve (team.h) one robot more than m saves at most 1 / (m + 1) of
 * the makespan, under the knee's 5 % from m = 20 on. */
static void set_cap(mp_plan *p)
{
    int *c = malloc(sizeof *c * (p->n ? p->n : 1)), m = 0;
    for (size_t k = 0; c && k < p->n; k++)
        if (p->L[k].count > 0) c[m++] = p->L[k].count;
    if (c && m) {
        qsort(c, (size_t)m, sizeof *c, cmp_int);
        p->cap = c[m - 1] < 2 * c[m / 2] ? c[m - 1] : 2 * c[m / 2];
        if (p->o.params.max_robots > 0 && p->o.params.max_robots < p->cap) p->cap = p->o.params.max_robots;
        int knee = (int)ceil(1 / MP_PROTO_TEAM_KNEE - 1e-9);
        if (p->cap > knee) p->cap = knee;
        if (p->fixed && p->cap > p->fits) p->cap = p->fits; /* (no team larger than the bases that fit) */
    }
    if (!c) p->oom = 1;
    free(c);
}

/* What a layer of pass `stage` runs with: its warm start and its count. */
static void wave_task(mp_plan *p, size_t k, size_t first)
{
    lay *y = &p->L[k];
    mp_plan_task *t = add_task(p, MP_PLAN_PARTITION, k);
    t->warm = k > first && has_result(&p->L[k - 1]) ? p->L[k - 1].r : NULL;
    if (p->stage == PASS2 && p->fixed) {
        t->params.robots = 0, t->params.max_robots = p->team; /* (the bases fix the count) */
        t->params.bases = p->bases, t->params.nbases = (size_t)p->team;
        t->warm = NULL;
    } else if (p->stage == PASS2) {
        t->params.robots = y->plan;
        t->params.max_robots = p->team > y->plan ? p->team : y->plan;
    } else if (p->cap > 0 && (y->count == 0 || y->count > p->cap) &&
               (t->params.max_robots == 0 || t->params.max_robots > p->cap)) {
        t->params.max_robots = p->cap;
    }
}

static int needs(const mp_plan *p, const lay *y)
{
    if (p->stage == PASS1) return y->l.in && y->code == MP_OK;
    if (p->fixed) return y->plan > 0 && has_result(y); /* (every layer, from the bases) */
    return y->plan > 0 && has_result(y) && y->plan != y->r->robots;
}

static void stage_total(mp_plan *p)
{
    p->done = p->total = 0;
    for (size_t k = 0; k < p->n; k++) p->total += p->stage == COUNT ? p->L[k].l.in && p->L[k].code == MP_OK : needs(p, &p->L[k]);
}

/* Team sizes are weighed by plans (EVAL): fixed bases, no team asked,
 * no count given. */
static int weighs_teams(const mp_plan *p)
{
    return p->fixed && p->o.team == 0 && p->o.params.robots == 0;
}

/* EVAL (fixed bases, no team asked): up to EVAL_LAYERS layers with pass-1
 * results, evenly spaced, and each team size's bases.  1 when there is
 * anything to weigh (0: the modelled curve then). */
static int setup_eval(mp_plan *p)
{
    if (!weighs_teams(p)) return 0;
    size_t with = 0;
    for (size_t k = 0; k < p->n; k++) with += has_result(&p->L[k]);
    int most = p->cap > 0 && p->cap < p->fits ? p->cap : p->fits;
    if (!with || most < 1) return 0;
    for (size_t k = 0, seen = 0; k < p->n && p->nsample < EVAL_LAYERS; k++)
        if (has_result(&p->L[k])) {
            size_t want = with <= EVAL_LAYERS ? seen : (seen * EVAL_LAYERS) / with;
            if (want == p->nsample) p->sample[p->nsample++] = k;
            seen++;
        }
    size_t tasks = (size_t)most * p->nsample;
    mp_plan_task *t = tasks > p->n ? realloc(p->tasks, sizeof *t * tasks) : p->tasks;
    p->eval_bases = calloc((size_t)most * (size_t)most, sizeof *p->eval_bases);
    p->eval_time = calloc(tasks, sizeof *p->eval_time);
    if (t) p->tasks = t;
    if (!t || !p->eval_bases || !p->eval_time) {
        p->oom = 1, p->nsample = 0;
        return 0;
    }
    p->eval_most = most;
    for (int m = 1; m <= most; m++) mp__footprint_place(&p->foot, m, p->eval_bases + (size_t)(m - 1) * (size_t)most);
    p->done = 0, p->total = tasks;
    return 1;
}

/* Every team size on every sampled layer, from its bases: one batch. */
static void eval_tasks(mp_plan *p)
{
    for (int m = 1; m <= p->eval_most; m++)
        for (size_t i = 0; i < p->nsample; i++) {
            mp_plan_task *t = add_task(p, MP_PLAN_PARTITION, p->sample[i]);
            t->team = m;
            t->params.robots = 0, t->params.max_robots = m;
            t->params.bases = p->eval_bases + (size_t)(m - 1) * (size_t)p->eval_most, t->params.nbases = (size_t)m;
        }
}

static void make_team(mp_plan *p);
static void finish(mp_plan *p);
static int start_gcode(mp_plan *p);
static void gcode_tasks(mp_plan *p);

mp_plan_task *mp_plan_next(mp_plan *p, size_t *n)
{
    for (size_t k = 0; k < p->ntasks; k++) clear_task(&p->tasks[k]);
    p->ntasks = 0;
    for (;;) {
        if (p->stage == COUNT && !p->issued) {
            stage_total(p);
            for (size_t k = 0; k < p->n; k++)
                if (p->L[k].l.in && p->L[k].code == MP_OK) add_task(p, MP_PLAN_COUNT, k);
            p->issued = 1;
        } else if (p->stage == COUNT) {
            set_cap(p);
            p->stage = PASS1, p->wave = 0;
            stage_total(p);
        } else if (p->stage == PASS1 || p->stage == PASS2) {
            if (p->wave == 0 && p->stage == PASS1 && p->total == 0) stage_total(p);
            if (p->stage == PASS2 && p->fixed && p->wave == 0) { /* (no warm start from bases: one batch) */
                for (size_t k = 0; k < p->n; k++)
                    if (needs(p, &p->L[k])) wave_task(p, k, k);
                p->wave = p->longest;
            }
            for (; p->wave < p->longest && !p->ntasks; p->wave++)
                for (size_t r = 0; r < p->nruns; r++)
                    if (p->start[r] + p->wave < p->start[r + 1] && needs(p, &p->L[p->start[r] + p->wave]))
                        wave_task(p, p->start[r] + p->wave, p->start[r]);
            if (p->ntasks) break;
            if (p->stage == PASS1 && setup_eval(p)) p->stage = EVAL, p->issued = 0;
            else if (p->stage == PASS1) make_team(p), p->stage = PASS2, p->wave = 0, stage_total(p);
            else p->stage = FOLLOW, p->issued = 0;
            continue;
        } else if (p->stage == EVAL && !p->issued) {
            eval_tasks(p);
            p->issued = 1;
        } else if (p->stage == EVAL) {
            make_team(p), p->stage = PASS2, p->wave = 0, stage_total(p);
        } else if (p->stage == FOLLOW && p->o.coherent && !p->issued) {
            add_task(p, MP_PLAN_FOLLOW, 0);
            p->issued = 1, p->done = 0, p->total = 1;
        } else if (p->stage == FOLLOW) {
            finish(p);
            p->stage = start_gcode(p) ? GCODE : DONE;
        } else if (p->stage == GCODE) {
            gcode_tasks(p);
            if (!p->ntasks) p->stage = DONE;
        }
        if (p->ntasks || p->stage == DONE) break;
    }
    *n = p->ntasks;
    return p->ntasks ? p->tasks : NULL;
}

/* A pass-2 answer that prints no sooner than pass 1's with fewer robots
 * gives way to it. */
static void keep_sooner(lay *y)
{
    if (y->first_r && (!has_result(y) || (y->plan > y->wanted && y->r->time_s >= y->first_r->time_s))) {
        free(y->text), mp_result_free(y->r);
        y->text = y->first_text, y->r = y->first_r, y->code = MP_OK;
    } else {
        free(y->first_text), mp_result_free(y->first_r);
    }
    y->first_text = NULL, y->first_r = NULL;
}

static void take(mp_plan *p, mp_plan_task *t)
{
    lay *y = &p->L[t->layer];
    if (p->stage == EVAL) { /* (a team size's time on a sampled layer) */
        size_t i = 0;
        while (i + 1 < p->nsample && p->sample[i] != t->layer) i++;
        p->eval_time[(size_t)(t->team - 1) * p->nsample + i] = t->code == MP_OK && t->r ? t->r->time_s : HUGE_VAL;
        int ends = t->code == MP_ECANCELED || t->code == MP_EDEADLINE; /* (the layers end so too, row by row) */
        if (t->code != MP_OK && t->code != MP_EUNREACH && !ends && !p->fail_code) /* (out of reach: that team
                                                                      cannot; busy, out of memory: no answer) */
            p->fail_code = t->code, snprintf(p->fail_msg, sizeof p->fail_msg, "weighing a team of %d: %s", t->team, t->msg);
        return;
    }
    if (t->kind == MP_PLAN_COUNT) {
        y->count = t->code == MP_OK ? t->robots : 0;
        return;
    }
    if (p->stage == PASS2) y->first_text = y->text, y->first_r = y->r, y->text = NULL, y->r = NULL;
    y->code = t->code;
    snprintf(y->msg, sizeof y->msg, "%s", t->msg);
    free(y->text), mp_result_free(y->r);
    y->text = t->text, y->r = t->r;
    t->text = NULL, t->r = NULL;
    if (p->stage == PASS1 && has_result(y)) y->wanted = y->r->robots;
    if (p->stage == PASS2 && p->fixed) free(y->first_text), mp_result_free(y->first_r), y->first_text = NULL, y->first_r = NULL;
    else if (p->stage == PASS2) keep_sooner(y);
}

static void take_gcode(mp_plan *p, mp_plan_task *t);

void mp_plan_step(mp_plan *p)
{
    for (size_t k = 0; k < p->ntasks; k++)
        if (p->tasks[k].kind == MP_PLAN_GCODE) take_gcode(p, &p->tasks[k]);
        else if (p->tasks[k].kind != MP_PLAN_FOLLOW) take(p, &p->tasks[k]);
        else if (p->tasks[k].code != MP_OK) p->oom = 1;
    p->done += p->ntasks;
}

void mp_plan_where(const mp_plan *p, int *pass, int *passes, size_t *done, size_t *total)
{
    int eval = p->eval_most > 0 || weighs_teams(p);
    *pass = p->stage == COUNT ? 0 : p->stage == PASS1 ? 1 : p->stage == EVAL ? 2 : 2 + eval;
    *pass += p->stage >= GCODE && p->o.gcode;
    *passes = 2 + eval + (p->o.gcode != 0);
    *done = p->done, *total = p->total;
}

int mp_plan_run(mp_plan *p, mp_plan_exec_fn exec, void *user)
{
    size_t n;
    for (mp_plan_task *t; (t = mp_plan_next(p, &n));) {
        int rc = exec(user, p, t, n);
        if (rc) return rc;
        mp_plan_step(p);
    }
    return 0;
}

/* --- the team -------------------------------------------------------- */

/* The most robots layer y can take: its N, or more up to its area over
 * robot.min_cell (cells worth a robot). */
static int takes(const mp_plan *p, const lay *y)
{
    double fit = p->o.params.robot.min_cell > 0 ? floor(y->r->area / p->o.params.robot.min_cell) : MP_MAX_ROBOTS;
    int f = fit > MP_MAX_ROBOTS ? MP_MAX_ROBOTS : (int)fit;
    return f > y->wanted ? f : y->wanted;
}

/* The layers as the team arithmetic sees them (team.h), from pass 1. */
static mp_proto_team_layer *team_layers(const mp_plan *p, int *most)
{
    mp_proto_team_layer *tl = calloc(p->n ? p->n : 1, sizeof *tl);
    *most = 1;
    for (size_t k = 0; tl && k < p->n; k++) {
        const lay *y = &p->L[k];
        tl[k].regions = y->l.regions, tl[k].holes = y->l.holes;
        if (!has_result(y)) continue;
        tl[k].robots = takes(p, y);
        for (int q = 0; q < y->r->robots; q++) tl[k].work_s += y->r->cells[q].time_s;
        tl[k].eff = y->r->time_s > 0 ? tl[k].work_s / (y->r->robots * y->r->time_s) : 1;
        if (y->wanted > *most) *most = y->wanted;
    }
    return tl;
}

/* The team's bases (fixed: every layer is partitioned from them in pass
 * 2, robot k standing at base k). */
static void place_bases(mp_plan *p)
{
    if (p->team < 1 || !(p->bases = calloc((size_t)p->team, sizeof *p->bases))) {
        p->oom |= p->team >= 1;
        p->fixed = 0;
        return;
    }
    mp__footprint_place(&p->foot, p->team, p->bases);
    for (size_t k = 0; k < p->n; k++) p->L[k].plan = has_result(&p->L[k]) ? p->team : 0;
}

/* The evaluated curve: each team size's scheduled times on the sampled
 * layers, scaled to the part by the layers' pass-1 work, plus the waits
 * (HUGE_VAL where a sampled layer could not be planned with that many). */
static void eval_curve(mp_plan *p, const mp_proto_team_layer *tl)
{
    double all = 0, sampled = 0;
    size_t planned = 0;
    for (size_t k = 0; tl && k < p->n; k++)
        if (tl[k].robots > 0) all += tl[k].work_s, planned++;
    for (size_t i = 0; tl && i < p->nsample; i++) sampled += tl[p->sample[i]].work_s;
    double scale = sampled > 0 ? all / sampled : 1;
    for (int m = 1; m <= p->eval_most; m++) {
        double t = 0;
        for (size_t i = 0; i < p->nsample; i++) t += p->eval_time[(size_t)(m - 1) * p->nsample + i];
        p->curve[m - 1] = isfinite(t) ? t * scale + (double)planned * p->o.params.robot.wait : HUGE_VAL;
    }
}

/* The curve over 1 .. most (the largest team under consideration: pass
 * 1's cap, or the largest count pass 1 gave; the team asked, if more),
 * the rule's team, the team, each layer's count for it. */
static void make_team(mp_plan *p)
{
    int wanted_most, *active = malloc(sizeof *active * (p->n ? p->n : 1));
    mp_proto_team_layer *tl = team_layers(p, &wanted_most);
    const mp_params *q = &p->o.params;
    p->most = p->cap > wanted_most ? p->cap : wanted_most;
    if (p->fixed && p->most > p->fits) p->most = p->fits; /* (no curve past the bases that fit) */
    if (p->o.team > p->most) p->most = p->o.team;
    if (q->nbases && (int)q->nbases > p->most) p->most = (int)q->nbases;
    if (p->eval_most) p->most = p->eval_most;
    p->curve = calloc((size_t)p->most, sizeof *p->curve);
    if (p->curve && p->eval_most) eval_curve(p, tl);
    else if (p->curve && tl && mp_proto_team_curve(tl, p->n, q->robot.wait, p->most, p->curve)) free(p->curve), p->curve = NULL;
    if (!tl || !active || !p->curve) {
        p->oom = 1; /* (no curve: each layer keeps its pass-1 answer, and the plan says it is not one) */
        free(tl), free(active);
        free(p->curve), p->curve = NULL, p->most = 0;
        p->team = wanted_most, p->source = "pass 1 (out of memory for the curve)";
        return;
    }
    p->recommended = mp_proto_team_recommend(p->curve, p->most);
    p->team = q->nbases ? (int)q->nbases : p->o.team > 0 ? p->o.team : q->robots > 0 ? q->robots
              : p->o.team < 0 ? wanted_most : p->recommended;
    p->source = q->nbases ? "bases" : p->o.team > 0 ? "asked" : p->o.team < 0 ? "none asked (team 0)" : "recommended";
    if (q->robots > 0) p->source = "robots given";
    p->smoothed = mp_proto_team_active(tl, p->n, p->team, active);
    for (size_t k = 0; k < p->n; k++)
        p->L[k].plan = q->nbases || q->robots > 0 || p->o.team < 0 ? 0 : active[k];
    free(tl), free(active);
    if (p->fixed) place_bases(p);
}

/* --- ids along z ----------------------------------------------------- */

/* The schedule's robot ids in doc as y->r's cells are numbered now (cell
 * k was the text's cell at[k]).  0, or -1. */
static int renumber_tasks(json_t *doc, const json_t *cells, const lay *y, const size_t *at)
{
    size_t n = (size_t)y->r->robots, i;
    json_t *tasks = json_object_get(json_object_get(doc, "schedule"), "tasks"), *t;
    json_int_t *from = malloc(sizeof *from * (n ? n : 1)), *to = malloc(sizeof *to * (n ? n : 1));
    int bad = !from || !to;
    for (size_t k = 0; !bad && k < n; k++)
        from[k] = json_integer_value(json_object_get(json_array_get(cells, at[k]), "robot")),
        to[k] = (json_int_t)y->r->cells[k].robot;
    json_array_foreach(tasks, i, t) {
        json_int_t r = json_integer_value(json_object_get(t, "robot")), q = json_integer_value(json_object_get(t, "near"));
        int border = json_is_integer(json_object_get(t, "near"));
        for (size_t k = 0; !bad && k < n; k++) {
            if (from[k] == r) bad |= json_object_set_new(t, "robot", json_integer(to[k]));
            if (border && from[k] == q) bad |= json_object_set_new(t, "near", json_integer(to[k]));
        }
    }
    free(from), free(to);
    return bad ? -1 : 0;
}

/* y's text renumbered as y->r now is (its sites were `before`): sites and
 * cells permuted, the schedule's ids with them, "carried" set. */
static int renumber(lay *y, const mp_site *before)
{
    unsigned long failures = mp_proto__json_failures();
    json_error_t je;
    int oom = 0;
    json_t *doc = mp_proto_json_load(y->text, strlen(y->text), (size_t)-1, 0, JSON_PRESERVE_ORDER, &je, &oom),
           *sites = json_object_get(doc, "sites"),
           *cells = json_object_get(doc, "cells"), *ns = json_array(), *nc = json_array();
    size_t n = (size_t)y->r->robots, *at = malloc(sizeof *at * (n ? n : 1)); /* (cell k was the text's at[k]) */
    int bad = !doc || !ns || !nc || !at;
    for (size_t k = 0; !bad && k < n; k++) {
        size_t o = 0;
        while (o + 1 < n && (before[o].x != y->r->sites[k].x || before[o].y != y->r->sites[k].y)) o++;
        json_t *cell = json_deep_copy(json_array_get(cells, at[k] = o));
        bad = !cell || json_array_append_new(nc, cell) || /* (nc owns it, even when it fails) */
              json_object_set_new(cell, "robot", json_integer((json_int_t)y->r->cells[k].robot)) ||
              json_array_append(ns, json_array_get(sites, o));
    }
    bad = bad || renumber_tasks(doc, cells, y, at);
    free(at);
    bad = bad || json_object_set(doc, "sites", ns) || json_object_set(doc, "cells", nc) ||
          json_object_set_new(doc, "carried", json_real(y->r->carried)) ||
          json_object_set_new(doc, "carried_max", json_real(y->r->carried_max));
    char *text = bad || mp_proto__json_failures() != failures ? NULL : mp_proto_dump(doc);
    if (text && mp_proto__json_failures() != failures) free(text), text = NULL;
    if (text) free(y->text), y->text = text;
    json_decref(ns), json_decref(nc), json_decref(doc);
    return text ? 0 : -1;
}

/* Robot ids follow the layer below, in layer order, among the team's. */
static int run_follow(mp_plan *p)
{
    for (size_t k = 1; k < p->n; k++) {
        lay *y = &p->L[k];
        mp_error err;
        if (!has_result(&p->L[k - 1]) || !has_result(y)) continue;
        mp_site *before = malloc(sizeof *before * (size_t)y->r->robots);
        if (!before) return -1;
        memcpy(before, y->r->sites, sizeof *before * (size_t)y->r->robots);
        int t = p->team > y->r->robots ? p->team : y->r->robots;
        int rc = mp_result_follow_team(p->L[k - 1].r, y->r, t, &err) != MP_OK || renumber(y, before);
        free(before);
        if (rc) return -1;
    }
    return 0;
}

/* --- the programs (GCODE) ------------------------------------------- */

/* Where robot id stands for its programs: the part's bases (planned or
 * given), NULL for mobile robots. */
static const mp_pt *gcode_bases(const mp_plan *p)
{
    if (p->fixed && p->bases) return p->bases;
    return p->o.params.nbases >= p->gcode_team ? p->o.params.bases : NULL;
}

/* After finish: programs only for a plan whose every layer is answered
 * (a program that skips a layer prints a different part).  1 when the
 * GCODE stage runs. */
static int start_gcode(mp_plan *p)
{
    const char *why;
    if (!p->o.gcode) return 0;
    int team = mp_plan_team(p);
    p->gcode_team = team > 0 ? (size_t)team : 1;
    if ((p->gcode_code = mp_plan_status(p, &why)) != MP_OK) {
        snprintf(p->gcode_msg, sizeof p->gcode_msg, "no programs: %s", why);
        return 0;
    }
    for (size_t k = 0; k < p->n; k++)
        if (p->L[k].code != MP_OK) {
            p->gcode_code = p->L[k].code;
            snprintf(p->gcode_msg, sizeof p->gcode_msg, "no programs: %zu of %zu layers failed (layer %zu: %s)", p->failed,
                     p->n, k, p->L[k].msg);
            return 0;
        }
    const mp_pt *b = gcode_bases(p);
    mp_gcode_opts o = mp_gcode_defaults(0, 0);
    o.robot_frame = p->o.robot_frame;
    mp_error err = {0, ""};
    if (!(p->gcode_heads = calloc(p->gcode_team, sizeof *p->gcode_heads))) mp_error_set(&err, MP_ENOMEM, "out of memory writing G-code");
    for (size_t id = 0; p->gcode_heads && id < p->gcode_team && err.code == MP_OK; id++) /* (the heads count in the bytes) */
        if (mp_gcode_header(&p->o.params, id, b ? &b[id] : NULL, &o, &p->gcode_heads[id], &err) == MP_OK)
            p->gcode_bytes += strlen(p->gcode_heads[id]);
    if ((p->gcode_code = err.code) != MP_OK) {
        snprintf(p->gcode_msg, sizeof p->gcode_msg, "no programs: %s", err.msg);
        return 0;
    }
    p->gcode_next = 0, p->done = 0, p->total = p->planned;
    return 1;
}

/* The next batch: up to GCODE_BATCH layers with robots, while the text
 * is within its limit and nothing failed. */
static void gcode_tasks(mp_plan *p)
{
    for (; p->gcode_code == MP_OK && p->gcode_next < p->n && p->ntasks < GCODE_BATCH; p->gcode_next++)
        if (has_result(&p->L[p->gcode_next])) add_task(p, MP_PLAN_GCODE, p->gcode_next);
}

/* Layer t->layer's programs, the nozzle half a layer above its section
 * (cut mid-layer). */
static void run_gcode(mp_plan_task *t, const mp_ctx *ctx)
{
    const mp_plan *p = t->plan;
    const lay *y = &p->L[t->layer];
    mp_error err = {0, ""};
    mp_gcode_opts o = mp_gcode_defaults((int)t->layer, (y->l.has_z ? y->l.z : 0) + p->o.params.robot.height / 2);
    o.robot_frame = p->o.robot_frame;
    if (ctx && ctx->cancel && atomic_load(ctx->cancel)) mp_error_set(&err, MP_ECANCELED, "canceled by the caller");
    else if (ctx && ctx->deadline_ns && mp_now_ns() > ctx->deadline_ns) mp_error_set(&err, MP_EDEADLINE, "deadline passed");
    else if (!(t->gcode = calloc(p->gcode_team, sizeof *t->gcode))) mp_error_set(&err, MP_ENOMEM, "out of memory writing G-code");
    else mp_gcode_team(y->r, &o, p->gcode_team, gcode_bases(p), t->gcode, &err);
    if ((t->code = err.code) != MP_OK) {
        snprintf(t->msg, sizeof t->msg, "layer %zu: %s", t->layer, err.msg);
        free_programs(t->gcode, p->gcode_team), t->gcode = NULL;
    }
}

static void take_gcode(mp_plan *p, mp_plan_task *t)
{
    size_t bytes = 0;
    for (size_t id = 0; t->gcode && id < p->gcode_team; id++) bytes += strlen(t->gcode[id]);
    if (t->code == MP_OK && p->o.max_gcode_bytes && p->gcode_bytes + bytes > p->o.max_gcode_bytes)
        t->code = MP_ETOOLARGE, snprintf(t->msg, sizeof t->msg, "the programs pass %zu bytes (max_gcode_bytes) at layer %zu of %zu",
                                         p->o.max_gcode_bytes, t->layer, p->n);
    if (t->code != MP_OK && p->gcode_code == MP_OK)
        p->gcode_code = t->code, snprintf(p->gcode_msg, sizeof p->gcode_msg, "no programs: %s", t->msg);
    if (t->code != MP_OK) return;
    p->L[t->layer].gcode = t->gcode, t->gcode = NULL;
    p->gcode_bytes += bytes;
}

int mp_plan_gcode_status(const mp_plan *p, const char **msg)
{
    int code = p->o.gcode ? p->gcode_code : MP_EPARAM;
    if (msg) *msg = !p->o.gcode ? "no programs were asked for" : p->gcode_msg;
    return code;
}

size_t mp_plan_gcode_team(const mp_plan *p)
{
    return p->gcode_team;
}

const char *mp_plan_gcode_head(const mp_plan *p, size_t robot)
{
    return p->gcode_code == MP_OK && p->gcode_heads && robot < p->gcode_team ? p->gcode_heads[robot] : NULL;
}

const char *mp_plan_gcode(const mp_plan *p, size_t k, size_t robot)
{
    return p->gcode_code == MP_OK && p->L[k].gcode && robot < p->gcode_team ? p->L[k].gcode[robot] : NULL;
}

/* --- the cells as solids --------------------------------------------- */

int mp_plan_3mf(const mp_plan *p, unsigned char **out, size_t *len, mp_error *err)
{
    const mp_result **r = malloc(sizeof *r * (p->n ? p->n : 1));
    double *z0 = malloc(sizeof *z0 * (p->n ? p->n : 1)), *z1 = malloc(sizeof *z1 * (p->n ? p->n : 1));
    if (!r || !z0 || !z1) {
        free(r), free(z0), free(z1);
        return mp_error_set(err, MP_ENOMEM, "out of memory writing the 3MF");
    }
    for (size_t k = 0; k < p->n; k++) {
        double z = p->L[k].l.z, below = k ? (z - p->L[k - 1].l.z) / 2 : 0, above = k + 1 < p->n ? (p->L[k + 1].l.z - z) / 2 : 0;
        if (!k) below = p->n > 1 ? above : p->o.params.robot.height / 2;
        if (k + 1 == p->n) above = p->n > 1 ? below : p->o.params.robot.height / 2;
        r[k] = has_result(&p->L[k]) ? p->L[k].r : NULL, z0[k] = z - below, z1[k] = z + above;
    }
    int team = mp_plan_team(p);
    mp_solid *s = NULL;
    size_t ns = 0;
    int rc = mp_solids(r, z0, z1, p->n, team > 0 ? (size_t)team : 1, &s, &ns, err);
    if (rc == MP_OK) rc = mp_proto_3mf(s, ns, (char **)out, len, err);
    mp_solids_free(s, ns);
    free(r), free(z0), free(z1);
    return rc;
}

/* --- the plan made --------------------------------------------------- */

/* The makespan (each layer's slowest robot plus the wait), the
 * utilisation (the robots' print time over team x the makespan's
 * printing: the waits between layers are the cell's, no robot could use
 * them), failures. */
static void finish(mp_plan *p)
{
    double work = 0;
    for (size_t k = 0; k < p->n; k++) {
        const lay *y = &p->L[k];
        if (y->code != MP_OK) p->failed++, p->unreachable += y->code == MP_EUNREACH;
        if (!has_result(y)) continue;
        p->planned++;
        p->makespan += y->r->time_s + p->o.params.robot.wait;
        for (int q = 0; q < y->r->robots; q++) work += y->r->cells[q].time_s;
    }
    int t = mp_plan_team(p);
    double printing = p->makespan - (double)p->planned * p->o.params.robot.wait; /* (the waits are the cell's, not idle robots') */
    p->utilisation = t > 0 && printing > 0 ? work / (t * printing) : 0;
}

int mp_plan_status(const mp_plan *p, const char **msg)
{
    if (msg) *msg = p->oom ? "out of memory planning the part" : p->fail_msg;
    return p->oom ? MP_ENOMEM : p->fail_code;
}

size_t mp_plan_count(const mp_plan *p)
{
    return p->n;
}

int mp_plan_outcome(const mp_plan *p, size_t k, const char **msg)
{
    *msg = p->L[k].msg;
    return p->L[k].code;
}

const mp_result *mp_plan_result(const mp_plan *p, size_t k)
{
    return has_result(&p->L[k]) ? p->L[k].r : NULL;
}

const mp_layer_in *mp_plan_section(const mp_plan *p, size_t k)
{
    return p->L[k].l.in;
}

const char *mp_plan_result_text(const mp_plan *p, size_t k)
{
    return has_result(&p->L[k]) ? p->L[k].text : NULL;
}

/* The team planned for, or the most ids a layer used when more. */
int mp_plan_team(const mp_plan *p)
{
    int t = p->team;
    for (size_t k = 0; k < p->n; k++)
        for (int q = 0; has_result(&p->L[k]) && q < p->L[k].r->robots; q++)
            if ((int)p->L[k].r->cells[q].robot >= t) t = (int)p->L[k].r->cells[q].robot + 1;
    return t;
}

/* "no plan" when more than half the layers that have a section failed. */
static int no_plan(const mp_plan *p)
{
    return p->failed > 0 && 2 * p->failed > p->failed + p->planned;
}

void mp_plan_line(const mp_plan *p, char *buf, size_t n)
{
    char failed[200] = "", hint[160] = "";
    size_t all = p->failed + p->planned;
    if (p->failed) snprintf(failed, sizeof failed, "%zu of %zu layers failed; ", p->failed, all);
    if (p->unreachable * 2 > p->failed && p->failed)
        snprintf(hint, sizeof hint, " (most are out of the robots' reach: is the mesh in other units? see units, scale)");
    if (no_plan(p)) {
        snprintf(buf, n, "no plan: %s%s", failed, hint);
        size_t l = strlen(buf);
        if (l >= 2 && buf[l - 2] == ';') buf[l - 2] = 0;
        return;
    }
    char fits[48] = "";
    if (p->fixed) snprintf(fits, sizeof fits, "; %d bases fit", p->fits);
    snprintf(buf, n, "%steam: %d robot%s (%s; the rule recommends %d%s), makespan %.0f s = %.2f h over %zu layers%s, "
                     "utilisation %.2f%s", failed, p->team, p->team == 1 ? "" : "s", p->source ? p->source : "", p->recommended, fits, p->makespan,
             p->makespan / 3600, p->planned, p->failed ? " (the planned layers only)" : "", p->utilisation, hint);
}

void mp_plan_figures_of(const mp_plan *p, mp_plan_figures *f)
{
    *f = (mp_plan_figures){p->team, p->recommended, p->most, p->source, p->curve, p->makespan, p->utilisation,
                           p->failed, p->planned, p->eval_most ? p->nsample : 0};
}

/* --- the summary ----------------------------------------------------- */

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* A layer's row: where it is, then its error, emptiness or robots. */
static json_t *row_json(const mp_plan *p, size_t k)
{
    const lay *y = &p->L[k];
    const mp_result *r = has_result(y) ? y->r : NULL;
    json_t *o = json_pack("{s:I,s:o,s:f,s:I,s:I}", "index", (json_int_t)k, "z", y->l.has_z ? json_real(y->l.z) : json_null(),
                          "area", y->l.area, "parts", (json_int_t)y->l.regions, "holes", (json_int_t)y->l.holes);
    if (o && (y->l.gaps_closed || y->l.open_dropped || y->l.united))
        json_object_set_new(o, "repaired", json_pack("{s:I,s:I,s:b,s:f}", "gaps_closed", (json_int_t)y->l.gaps_closed,
                                                     "open_dropped", (json_int_t)y->l.open_dropped, "united", y->l.united,
                                                     "area_change", y->l.united && y->l.area_before > 0
                                                                        ? y->l.area / y->l.area_before - 1 : 0.0));
    if (!o) return NULL;
    if (y->code != MP_OK)
        json_object_set_new(o, "error", json_pack("{s:s,s:s}", "code", mp_proto_code_name(y->code), "message", y->msg));
    else if (!r)
        json_object_set_new(o, "robots", json_integer(0)), json_object_set_new(o, "empty", json_true());
    else {
        json_object_set_new(o, "robots", json_integer(r->robots));
        json_object_set_new(o, "robots_wanted", json_integer(y->wanted));
        json_object_set_new(o, "time_s", json_real(r->time_s));
        json_object_set_new(o, "max_over_min", json_real(r->imbalance.max_over_min));
        json_object_set_new(o, "efficiency", json_real(r->imbalance.efficiency));
        json_object_set_new(o, "carried", r->carried >= 0 ? json_real(r->carried) : json_null());
        json_object_set_new(o, "carried_max", r->carried_max >= 0 ? json_real(r->carried_max) : json_null());
    }
    return o;
}

/* The median of v[0 .. n) (sorted here), or null. */
static json_t *median(double *v, size_t n)
{
    if (!n) return json_null();
    qsort(v, n, sizeof *v, cmp_double);
    return json_real(v[n / 2]);
}

/* Each robot id's time, area and layers. */
static json_t *robots_json(const mp_plan *p)
{
    int t = mp_plan_team(p);
    double *ts = calloc((size_t)t + 1, sizeof *ts), *as = calloc((size_t)t + 1, sizeof *as);
    long *nl = calloc((size_t)t + 1, sizeof *nl);
    json_t *a = ts && as && nl ? json_array() : NULL;
    for (size_t k = 0; a && k < p->n; k++)
        for (int q = 0; has_result(&p->L[k]) && q < p->L[k].r->robots; q++) {
            const mp_cell *c = &p->L[k].r->cells[q];
            ts[c->robot] += c->time_s, as[c->robot] += c->area, nl[c->robot]++;
        }
    for (int id = 0; a && id < t; id++)
        json_array_append_new(a, json_pack("{s:i,s:f,s:f,s:I}", "id", id, "time_s", ts[id], "area_mm2", as[id], "layers",
                                           (json_int_t)nl[id]));
    free(ts), free(as), free(nl);
    return a;
}

/* The team: the rule, the curve, the team and where it comes from. */
static json_t *team_json(const mp_plan *p)
{
    json_t *curve = json_array();
    for (int m = 1; curve && m <= p->most; m++)
        json_array_append_new(curve, json_pack("{s:i,s:o}", "robots", m, "makespan_s", /* (null: that many cannot plan it) */
                                               isfinite(p->curve[m - 1]) ? json_real(p->curve[m - 1]) : json_null()));
    char line[512];
    mp_plan_line(p, line, sizeof line);
    return json_pack("{s:i,s:o,s:s,s:s,s:o,s:I,s:f,s:o,s:s}", "recommended", p->recommended, "size",
                     no_plan(p) ? json_null() : json_integer(p->team), "source", p->source ? p->source : "", "rule",
                     MP_PROTO_TEAM_RULE, "curve", curve, "blips_smoothed", (json_int_t)p->smoothed, "utilisation",
                     p->utilisation, "fits", p->fixed ? json_integer(p->fits) : json_null(), "line", line);
}

/* The planned bases as [[x, y], ...] (a --bases file), or null (mobile,
 * or bases given: those are in params). */
static json_t *bases_json(const mp_plan *p)
{
    if (!p->fixed || !p->bases) return json_null();
    json_t *a = json_array();
    for (int k = 0; a && k < p->team; k++) json_array_append_new(a, json_pack("[f,f]", p->bases[k].x, p->bases[k].y));
    return a;
}

/* The length of a ring set's outlines, mm. */
static double outline(const mp_cell_poly *p)
{
    double len = 0;
    for (size_t r = 0; r < p->nrings; r++)
        for (size_t i = 0, n = p->rings[r].n; i < n; i++) {
            mp_pt a = p->rings[r].pts[i], b = p->rings[r].pts[(i + 1) % n];
            len += hypot(b.x - a.x, b.y - a.y);
        }
    return len;
}

/* Layer k's seams (the borders between two robots' cells), mm: half of
 * what the cells' and islands' outlines have beyond the section's. */
static double seam_length(const mp_plan *p, size_t k)
{
    const lay *y = &p->L[k];
    double cells = 0, section = 0;
    for (int c = 0; c < y->r->robots; c++) {
        for (size_t q = 0; q < y->r->cells[c].npolys; q++) cells += outline(&y->r->cells[c].polys[q]);
        for (size_t i = 0; i < y->r->cells[c].nislands; i++) cells += outline(&y->r->cells[c].islands[i].poly);
    }
    for (size_t q = 0; q < y->l.in->npolys; q++)
        for (size_t r = 0; r < y->l.in->polys[q].nrings; r++) {
            const mp_ring_in *g = &y->l.in->polys[q].rings[r];
            for (size_t i = 0; i < g->n; i++)
                section += hypot(g->pts[(i + 1) % g->n].x - g->pts[i].x, g->pts[(i + 1) % g->n].y - g->pts[i].y);
        }
    return fmax(0, (cells - section) / 2);
}

/* summary.seams: their length over the layers, and the area of the cold
 * joints they make (each layer's seams times its thickness: the gap to
 * the next section, or robot.height without heights). */
static json_t *seams_json(const mp_plan *p)
{
    double len = 0, area = 0;
    for (size_t k = 0; k < p->n; k++) {
        if (!has_result(&p->L[k])) continue;
        const mp_layer_in *a = p->L[k].l.in, *b = k + 1 < p->n ? p->L[k + 1].l.in : k ? p->L[k - 1].l.in : NULL;
        double h = a->has_z && b && b->has_z && b->z != a->z ? fabs(b->z - a->z) : p->o.params.robot.height, l = seam_length(p, k);
        len += l, area += l * h;
    }
    return json_pack("{s:f,s:f,s:f}", "length_mm", len, "area_mm2", area, "stagger_mm", p->o.params.seam_stagger);
}

/* The programs: {"robots", "bytes" (heads and layers), "frame"}, or why there are none
 * {"code", "message"}. */
static json_t *gcode_json(const mp_plan *p)
{
    if (p->gcode_code != MP_OK)
        return json_pack("{s:s,s:s}", "code", mp_proto_code_name(p->gcode_code), "message", p->gcode_msg);
    return json_pack("{s:I,s:I,s:s}", "robots", (json_int_t)p->gcode_team, "bytes", (json_int_t)p->gcode_bytes, "frame",
                     p->o.robot_frame ? "robot" : "cell");
}

json_t *mp_plan_summary(const mp_plan *p)
{
    unsigned long failures = mp_proto__json_failures(); /* (never a summary with a member missing) */
    json_t *layers = json_array();
    int *robots = malloc(sizeof *robots * (p->n ? p->n : 1)), *act = malloc(sizeof *act * (p->n ? p->n : 1)), most = 0;
    double *carried = malloc(sizeof *carried * (p->n ? p->n : 1)), *of = malloc(sizeof *of * (p->n ? p->n : 1));
    mp_proto_team_layer *tl = calloc(p->n ? p->n : 1, sizeof *tl);
    size_t nr = 0, nc = 0, no = 0, repaired = 0;
    int bad = !layers || !robots || !act || !carried || !of || !tl;
    for (size_t k = 0; !bad && k < p->n; k++) {
        const lay *y = &p->L[k];
        bad = json_array_append_new(layers, row_json(p, k));
        repaired += y->l.gaps_closed || y->l.open_dropped || y->l.united;
        if (!has_result(y)) continue;
        tl[nr] = (mp_proto_team_layer){y->r->robots, 0, 1, y->l.regions, y->l.holes};
        act[nr] = robots[nr] = y->r->robots, nr++;
        most = y->r->robots > most ? y->r->robots : most;
        if (y->r->carried >= 0) carried[nc++] = y->r->carried;
        if (y->r->carried >= 0 && y->r->carried_max > 0) of[no++] = y->r->carried / y->r->carried_max;
    }
    size_t blips = bad ? 0 : mp_proto_team_blips(tl, act, nr);
    if (!bad) qsort(robots, nr, sizeof *robots, cmp_int);
    json_t *s = bad ? NULL : json_pack("{s:o,s:I,s:I,s:s,s:i,s:o,s:I,s:o,s:o,s:f,s:f,s:o,s:I,s:o,s:o}", "layers", layers,
        "failed_layers", (json_int_t)p->failed, "planned_layers", (json_int_t)p->planned, "plan",
        no_plan(p) ? "none" : p->failed ? "partial" : "complete", "robots_max", most, "robots_median",
        nr ? json_integer(robots[nr / 2]) : json_null(), "repaired_layers", (json_int_t)repaired, "team", team_json(p),
        "makespan_s", no_plan(p) ? json_null() : json_real(p->makespan), "utilisation", p->utilisation, "wait_s",
        p->o.params.robot.wait, "robots", robots_json(p), "blips", (json_int_t)blips, "carried_median",
        median(carried, nc), "carried_of_possible_median", median(of, no));
    if (s) json_object_set_new(s, "bases", bases_json(p));
    if (s) json_object_set_new(s, "seams", seams_json(p));
    if (s && p->o.gcode) json_object_set_new(s, "gcode", gcode_json(p));
    if (bad) json_decref(layers);
    free(robots), free(act), free(carried), free(of), free(tl);
    if (s && mp_proto__json_failures() != failures) json_decref(s), s = NULL;
    return s;
}

char *mp_plan_layer_json(const mp_layer_in *in)
{
    json_t *polys = json_array();
    for (size_t p = 0; polys && p < in->npolys; p++) {
        json_t *rings = json_array();
        for (size_t r = 0; rings && r < in->polys[p].nrings; r++) {
            const mp_ring_in *g = &in->polys[p].rings[r];
            json_t *pts = json_array();
            for (size_t i = 0; pts && i <= g->n && g->n; i++) {
                size_t at = i < g->n ? i : 0;
                if (i == g->n && g->pts[0].x == g->pts[g->n - 1].x && g->pts[0].y == g->pts[g->n - 1].y) break;
                json_array_append_new(pts, json_pack("[f,f]", g->pts[at].x, g->pts[at].y)); /* (closed, as GeoJSON is) */
            }
            json_array_append_new(rings, pts);
        }
        json_array_append_new(polys, rings);
    }
    json_t *doc = polys ? json_pack("{s:{s:s,s:o}}", "geometry", "type", "MultiPolygon", "coordinates", polys) : NULL;
    if (doc && in->has_z) json_object_set_new(doc, "z", json_real(in->z));
    char *text = doc ? json_dumps(doc, JSON_COMPACT | JSON_REAL_PRECISION(17)) : NULL;
    json_decref(doc);
    return text;
}
