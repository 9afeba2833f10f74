/*
 * select.c - greedy selection, naive and lazy (select.h).
 */
#include "select.h"

#include <stdlib.h>
#include <string.h>

#include "disks.h"
#include "error.h"
#include "rng.h"

typedef struct state {
    const mp__mat *m;
    uint64_t *key;   /* random tie-break key per vertex */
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

/* Is a preferred over b among tied candidates? */
static int prefer(const state *st, size_t a, size_t b)
{
    int da = st->m->v[a].degree, db = st->m->v[b].degree;
    if (da != db) return da > db;
    if (st->key[a] != st->key[b]) return st->key[a] < st->key[b];
    return a < b;
}

static int tied(double f, double best)
{
    return f >= best - MP_SELECT_TIE_TOL * best;
}

/* Naive round: evaluate every free vertex. Returns the pick or (size_t)-1. */
static size_t round_naive(state *st, double *fbest)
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
    *fbest = best;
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
static size_t round_lazy(state *st, heap *h, size_t *tie, size_t rnd, double *fbest)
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
    *fbest = best < 0 ? 0 : best;
    return pick;
}

int mp__select(const mp__mat *m, double alpha, int cap, uint64_t seed, int lazy, const mp_ctx *ctx,
               mp__selection *sel, mp_error *err)
{
    size_t nv = m->nv;
    state st = {m, malloc(sizeof(uint64_t) * nv), calloc(nv, 1), malloc(sizeof(double) * nv),
                malloc(sizeof(size_t) * nv), malloc(sizeof(mp__disk) * (MP_MAX_ROBOTS + 1)), 0, 0};
    heap h = {malloc(sizeof(size_t) * nv), 0, st.gain};
    size_t *tie = malloc(sizeof(size_t) * nv);
    memset(sel, 0, sizeof *sel);
    sel->picks = malloc(sizeof(mp_pick) * (MP_MAX_ROBOTS + 1));
    int rc = MP_OK;
    if (!st.key || !st.taken || !st.gain || !st.round || !st.S || !h.a || !tie || !sel->picks) {
        rc = mp__seterr(err, MP_ENOMEM, "out of memory in the selection");
        goto out;
    }
    if (cap <= 0 || cap > MP_MAX_ROBOTS) cap = MP_MAX_ROBOTS;
    mp__rng rng;
    mp__rng_seed(&rng, seed);
    for (size_t v = 0; v < nv; v++) {
        st.key[v] = mp__rng_next(&rng);
        st.gain[v] = MP_PI * m->v[v].r * m->v[v].r; /* f with S empty, exact */
        st.round[v] = 0;
        if (lazy) heap_push(&h, v);
    }
    double f1 = 0;
    sel->stop = MP_STOP_EXHAUSTED;
    for (size_t rnd = 0;; rnd++) {
        if ((rc = mp__interrupted(ctx, err)) != MP_OK) goto out;
        double f;
        size_t v = lazy ? round_lazy(&st, &h, tie, rnd, &f) : round_naive(&st, &f);
        if (v == (size_t)-1) break;
        if (rnd == 0) f1 = f;
        double ratio = f / f1;
        int deg = m->v[v].degree;
        if (rnd > 0 && ratio < alpha) {
            sel->stop = MP_STOP_ALPHA;
            sel->next_f = f, sel->next_ratio = ratio;
            break;
        }
        if (sel->robots + deg > cap) {
            sel->stop = MP_STOP_CAP;
            sel->next_f = f, sel->next_ratio = ratio;
            if (rnd > 0) break;
            deg = cap; /* the first vertex alone asks for more than the cap */
            sel->capped = 1;
        }
        st.taken[v] = 1;
        st.S[st.nS++] = (mp__disk){m->v[v].x, m->v[v].y, m->v[v].r};
        sel->picks[sel->n++] = (mp_pick){m->v[v].x, m->v[v].y, m->v[v].r, m->v[v].degree, f, ratio, v};
        sel->robots += deg;
        if (sel->capped) break;
    }
    if (sel->stop == MP_STOP_CAP) sel->capped = 1;
out:
    sel->evaluations = st.evals;
    free(st.key);
    free(st.taken);
    free(st.gain);
    free(st.round);
    free(st.S);
    free(h.a);
    free(tie);
    if (rc != MP_OK) {
        free(sel->picks);
        sel->picks = NULL;
        sel->n = 0;
    }
    return rc;
}
