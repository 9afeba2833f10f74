/*
 * select.c - greedy selection, naive and lazy (select.h).
 */
#include "select.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "disks.h"
#include "errors.h"

_Static_assert(MP_DISKS_MAX >= MP_MAX_ROBOTS, "a gain is taken against at most MP_MAX_ROBOTS disks");

typedef struct state {
    mp__mat *m;
    mp_pt centroid;
    char *taken;
    double *gain;    /* latest gain (an upper bound when stale) */
    size_t *round;   /* round in which gain was computed */
    mp__disk *S;     /* selected disks, in order */
    size_t nS;
    long evals;
} state;

static double eval(state *st, size_t v)
{
    const mp_mat_vertex *p = &st->m->v[v];
    st->evals++;
    return mp__disk_gain((mp__disk){p->x, p->y, p->r}, st->S, st->nS);
}

/* Tie rule 2 at the point (x, y): the distance to the centroid in the
 * first round (smaller is better), then to the nearest chosen centre
 * (larger is better); returned as a key where larger is better. */
static double spread_at(const state *st, double x, double y)
{
    if (st->nS == 0) return -mp__len(x - st->centroid.x, y - st->centroid.y);
    double d = HUGE_VAL;
    for (size_t k = 0; k < st->nS; k++) d = fmin(d, mp__len(x - st->S[k].x, y - st->S[k].y));
    return d;
}

static double spread_key(const state *st, size_t v)
{
    return spread_at(st, st->m->v[v].x, st->m->v[v].y);
}

/* Is a preferred over b among tied candidates?  (select.h, rules 1-3.) */
static int prefer(state *st, size_t a, size_t b)
{
    int da = mp__mat_degree(st->m, a), db = mp__mat_degree(st->m, b);
    if (da != db) return da > db;
    double ka = spread_key(st, a), kb = spread_key(st, b);
    if (ka != kb) return ka > kb;
    const mp_mat_vertex *p = &st->m->v[a], *q = &st->m->v[b];
    if (p->x != q->x) return p->x < q->x;
    if (p->y != q->y) return p->y < q->y;
    return a < b;
}

static int tied(double f, double best)
{
    return f >= best - MP_SELECT_TIE_TOL * best;
}

/* Naive round: evaluate every free vertex. Returns the pick or (size_t)-1. */
static size_t round_naive(state *st, double *fbest, double *fmax)
{
    double best = 0;
    for (size_t v = 0; v < st->m->nv; v++) {
        if (st->taken[v]) continue;
        st->gain[v] = eval(st, v);
        if (st->gain[v] > best) best = st->gain[v];
    }
    size_t pick = (size_t)-1;
    for (size_t v = 0; v < st->m->nv && best > 0; v++)
        if (!st->taken[v] && tied(st->gain[v], best) && (pick == (size_t)-1 || prefer(st, v, pick))) pick = v;
    *fbest = pick == (size_t)-1 ? 0 : st->gain[pick];
    *fmax = best;
    return pick;
}

/* Max-heap of vertices by gain (ties by index, for a fixed layout). */
typedef struct heap {
    size_t *a;
    size_t n;
    const double *g;
} heap;

static int above(const heap *h, size_t x, size_t y)
{
    return h->g[x] > h->g[y] || (h->g[x] == h->g[y] && x < y);
}

static void heap_push(heap *h, size_t v)
{
    size_t i = h->n++;
    h->a[i] = v;
    while (i > 0 && above(h, h->a[i], h->a[(i - 1) / 2])) {
        size_t p = (i - 1) / 2, t = h->a[p];
        h->a[p] = h->a[i];
        h->a[i] = t;
        i = p;
    }
}

static size_t heap_pop(heap *h)
{
    size_t top = h->a[0], i = 0;
    h->a[0] = h->a[--h->n];
    for (;;) {
        size_t l = 2 * i + 1, r = l + 1, b = i;
        if (l < h->n && above(h, h->a[l], h->a[b])) b = l;
        if (r < h->n && above(h, h->a[r], h->a[b])) b = r;
        if (b == i) break;
        size_t t = h->a[b];
        h->a[b] = h->a[i];
        h->a[i] = t;
        i = b;
    }
    return top;
}

/* Lazy round: refresh only the vertices whose bound reaches the tie
 * threshold of the true maximum.  tie[] is scratch (nv entries). */
static size_t round_lazy(state *st, heap *h, size_t *tie, size_t rnd, double *fbest, double *fmax)
{
    double best = -1;
    size_t nt = 0;
    while (h->n > 0) {
        size_t v = h->a[0];
        if (best >= 0 && !tied(st->gain[v], best)) break;
        heap_pop(h);
        if (st->round[v] != rnd) {
            st->gain[v] = eval(st, v);
            st->round[v] = rnd;
        }
        if (best < 0 || tied(st->gain[v], best)) {
            tie[nt++] = v;
            if (st->gain[v] > best) best = st->gain[v];
        } else {
            heap_push(h, v);
        }
    }
    size_t pick = (size_t)-1;
    for (size_t k = 0; k < nt; k++)
        if (best > 0 && tied(st->gain[tie[k]], best) && (pick == (size_t)-1 || prefer(st, tie[k], pick)))
            pick = tie[k];
    for (size_t k = 0; k < nt; k++)
        if (tie[k] != pick) heap_push(h, tie[k]);
    *fbest = pick == (size_t)-1 ? 0 : st->gain[pick];
    *fmax = best < 0 ? 0 : best;
    return pick;
}

/* The disk at the point a fraction t of the way from vertex v to u. */
static mp__disk along(const state *st, size_t v, size_t u, double t)
{
    const mp_mat_vertex *a = &st->m->v[v], *b = &st->m->v[u];
    mp_pt p = {a->x + t * (b->x - a->x), a->y + t * (b->y - a->y)};
    return (mp__disk){p.x, p.y, mp__bindex_dist(st->m->bi, p)};
}

/* What polish maximises at disk d: its gain, or (plateau) its spread key
 * while its gain stays tied with the round's best. */
static double polish_goal(state *st, mp__disk d, int plateau, double best, double *gain)
{
    *gain = mp__disk_gain(d, st->S, st->nS);
    st->evals++;
    if (!plateau) return *gain;
    return tied(*gain, best) ? spread_at(st, d.x, d.y) : -HUGE_VAL;
}

/* Moves the pick v (degree <= 2) along the medial axis to its neighbours
 * of the same degree, by golden-section search, to where the rule that
 * chose it (the gain, or on a plateau of tied gains the spread key) is
 * best: the sampled axis has its vertices half a sample spacing apart, the
 * continuous one does not.  *d, *f: the pick's disk and gain. */
static void polish(state *st, size_t v, double best, mp__disk *d, double *f)
{
    mp__mat *m = st->m;
    int deg = mp__mat_degree(m, v);
    if (deg > 2) return; /* junctions are exact already */
    for (size_t k = m->adj_off[v]; k < m->adj_off[v + 1]; k++) {
        size_t u = m->adj[k];
        if (mp__mat_degree(m, u) != deg) continue;
        double g;
        int plateau = tied(mp__disk_gain(along(st, v, u, 0.5), st->S, st->nS), best) &&
                      tied(mp__disk_gain(along(st, v, u, 1), st->S, st->nS), best);
        double cur = polish_goal(st, *d, plateau, best, &g);
        double lo = 0, hi = 1, phi = 0.6180339887498949;
        double t1 = hi - phi * (hi - lo), t2 = lo + phi * (hi - lo), g1, g2;
        double j1 = polish_goal(st, along(st, v, u, t1), plateau, best, &g1);
        double j2 = polish_goal(st, along(st, v, u, t2), plateau, best, &g2);
        for (int it = 0; it < 24; it++) {
            if (j1 >= j2) {
                hi = t2, t2 = t1, j2 = j1, g2 = g1;
                t1 = hi - phi * (hi - lo);
                j1 = polish_goal(st, along(st, v, u, t1), plateau, best, &g1);
            } else {
                lo = t1, t1 = t2, j1 = j2, g1 = g2;
                t2 = lo + phi * (hi - lo);
                j2 = polish_goal(st, along(st, v, u, t2), plateau, best, &g2);
            }
        }
        double t = j1 >= j2 ? t1 : t2, j = j1 >= j2 ? j1 : j2, gt = j1 >= j2 ? g1 : g2;
        if (j > cur) {
            *d = along(st, v, u, t);
            *f = gt;
        }
    }
}

/* The whole greedy order, until no vertex gains area or the cap. */
static int run_order(state *st, int cap, int lazy, const mp_ctx *ctx, mp__selection *sel, mp_error *err)
{
    mp__mat *m = st->m;
    size_t nv = m->nv;
    heap h = {malloc(sizeof(size_t) * nv), 0, st->gain};
    size_t *tie = malloc(sizeof(size_t) * nv);
    int rc = MP_OK;
    if (!h.a || !tie) {
        rc = mp__seterr(err, MP_ENOMEM, "out of memory in the selection");
        goto out;
    }
    for (size_t v = 0; v < nv; v++) {
        st->gain[v] = MP_PI * m->v[v].r * m->v[v].r; /* f with S empty, exact */
        st->round[v] = 0;
        if (lazy) heap_push(&h, v);
    }
    double f1 = 0;
    int robots = 0;
    sel->end = MP_STOP_EXHAUSTED;
    for (size_t rnd = 0;; rnd++) {
        if ((rc = mp__interrupted(ctx, err)) != MP_OK) goto out;
        double f, best;
        size_t v = lazy ? round_lazy(st, &h, tie, rnd, &f, &best) : round_naive(st, &f, &best);
        if (v == (size_t)-1) break;
        mp__disk d = {m->v[v].x, m->v[v].y, m->v[v].r};
        polish(st, v, best, &d, &f);
        if (rnd == 0) f1 = f;
        double ratio = f / f1;
        if (ratio < MP_SELECT_MIN_RATIO) break; /* too little to be worth a robot */
        int deg = mp__mat_degree(m, v);
        if (robots + deg > cap) {
            sel->end = MP_STOP_CAP;
            sel->end_f = f, sel->end_ratio = ratio;
            if (rnd > 0) break;
            deg = cap; /* the first vertex alone asks for more than the cap */
            sel->capped = 1;
        }
        st->taken[v] = 1;
        st->S[st->nS++] = d;
        sel->picks[sel->nall] = (mp_pick){d.x, d.y, d.r, m->v[v].degree, f, ratio, v};
        robots += deg;
        sel->robots_at[sel->nall++] = robots;
        if (sel->capped) break;
    }
out:
    free(h.a);
    free(tie);
    return rc;
}

void mp__select_cut(mp__selection *sel, double alpha)
{
    size_t n = sel->nall ? 1 : 0;
    while (n < sel->nall && sel->picks[n].ratio >= alpha) n++;
    sel->n = n;
    sel->robots = n ? sel->robots_at[n - 1] : 0;
    if (n < sel->nall) {
        sel->stop = MP_STOP_ALPHA;
        sel->next_f = sel->picks[n].f, sel->next_ratio = sel->picks[n].ratio;
    } else {
        sel->stop = sel->end;
        sel->next_f = sel->end_f, sel->next_ratio = sel->end_ratio;
    }
    sel->capped = sel->stop == MP_STOP_CAP;
}

int mp__select(mp__mat *m, mp_pt centroid, double alpha, int cap, int lazy, const mp_ctx *ctx,
               mp__selection *sel, mp_error *err)
{
    size_t nv = m->nv;
    state st = {m, centroid, calloc(nv, 1), malloc(sizeof(double) * nv), malloc(sizeof(size_t) * nv),
                malloc(sizeof(mp__disk) * (MP_MAX_ROBOTS + 1)), 0, 0};
    memset(sel, 0, sizeof *sel);
    sel->picks = malloc(sizeof(mp_pick) * (MP_MAX_ROBOTS + 1));
    sel->robots_at = malloc(sizeof(int) * (MP_MAX_ROBOTS + 1));
    int rc = MP_OK;
    if (cap <= 0 || cap > MP_MAX_ROBOTS) cap = MP_MAX_ROBOTS;
    if (!st.taken || !st.gain || !st.round || !st.S || !sel->picks || !sel->robots_at)
        rc = mp__seterr(err, MP_ENOMEM, "out of memory in the selection");
    else
        rc = run_order(&st, cap, lazy, ctx, sel, err);
    sel->evaluations = st.evals;
    free(st.taken);
    free(st.gain);
    free(st.round);
    free(st.S);
    if (rc != MP_OK) {
        mp__selection_clear(sel);
        return rc;
    }
    mp__select_cut(sel, alpha);
    return MP_OK;
}

/* Running minimum of the gain ratios of picks 1..k (pick 0 is 1): the
 * selection for alpha takes pick k exactly when this is >= alpha. */
static double floor_at(const mp__selection *sel, size_t k, double prev)
{
    return k == 0 ? 1 : sel->picks[k].ratio < prev ? sel->picks[k].ratio : prev;
}

size_t mp__select_curve(const mp__selection *sel, mp_alpha_step *out)
{
    size_t n = 0;
    double m = 1;
    /* k + 1 picks for alpha in (m_{k+1}, m_k], m_0 = 1, m_nall = 0 */
    for (size_t k = 0; k < sel->nall; k++) {
        m = floor_at(sel, k, m);
        double below = k + 1 < sel->nall ? floor_at(sel, k + 1, m) : 0;
        if (below >= m) continue; /* an empty step (equal ratios) */
        out[n++] = (mp_alpha_step){below, m, sel->robots_at[k], k + 1};
    }
    for (size_t i = 0, j = n ? n - 1 : 0; i < j; i++, j--) { /* ascending alpha */
        mp_alpha_step t = out[i];
        out[i] = out[j];
        out[j] = t;
    }
    return n;
}

double mp__select_margin(const mp__selection *sel, double alpha)
{
    double m = 1, above = HUGE_VAL;
    for (size_t k = 0; k < sel->n; k++) m = floor_at(sel, k, m);
    if (sel->n >= 2) above = m - alpha; /* raising alpha past m drops the last pick */
    double below = sel->stop == MP_STOP_ALPHA ? alpha - sel->next_ratio : HUGE_VAL;
    return above < below ? above : below;
}

void mp__selection_clear(mp__selection *sel)
{
    free(sel->picks);
    free(sel->robots_at);
    sel->picks = NULL;
    sel->robots_at = NULL;
    sel->nall = sel->n = 0;
}
