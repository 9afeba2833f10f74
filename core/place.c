/*
 * place.c - genetic algorithm and boundary refinement (place.h).
 */
#include "place.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "error.h"
#include "rng.h"

typedef struct ga {
    const mp__samples *s;
    mp__cellarea *eval;
    size_t n;          /* sites */
    mp_pt *pts;        /* scratch: site positions */
    double *areas;     /* scratch */
    char *used;        /* s->n marks, all zero between uses */
    mp__rng rng;
    long evals, fallbacks;
} ga;

double mp__imbalance_objective(const double *areas, size_t n)
{
    double mean = 0, v = 0;
    for (size_t k = 0; k < n; k++) mean += areas[k];
    mean /= (double)n;
    for (size_t k = 0; k < n; k++) v += (areas[k] - mean) * (areas[k] - mean);
    return (double)n * v;
}

static double fitness(ga *g, const size_t *genes)
{
    for (size_t k = 0; k < g->n; k++) g->pts[k] = g->s->pts[genes[k]];
    g->fallbacks += mp__cellarea_eval(g->eval, g->pts, g->n, g->areas);
    g->evals++;
    return mp__imbalance_objective(g->areas, g->n);
}

static int cmp_size(const void *a, const void *b)
{
    size_t x = *(const size_t *)a, y = *(const size_t *)b;
    return x < y ? -1 : x > y;
}

/* Replaces repeated genes by random unused samples, then sorts. */
static void repair(ga *g, size_t *genes)
{
    for (size_t k = 0; k < g->n; k++) {
        while (g->used[genes[k]]) genes[k] = mp__rng_below(&g->rng, g->s->n);
        g->used[genes[k]] = 1;
    }
    for (size_t k = 0; k < g->n; k++) g->used[genes[k]] = 0;
    qsort(genes, g->n, sizeof *genes, cmp_size);
}

/* Sample `steps` positions along the ring of sample i (wrapping). */
static size_t slide(const mp__samples *s, size_t i, long steps)
{
    size_t r = s->ring[i], a = s->ring_off[r], m = s->ring_off[r + 1] - a;
    long li = ((long)(i - a) + steps) % (long)m;
    return a + (size_t)(li < 0 ? li + (long)m : li);
}

/* Evenly spaced sites with a random offset, or random ones. */
static void init_one(ga *g, size_t *genes, int even)
{
    double step = (double)g->s->n / (double)g->n, off = mp__rng_unit(&g->rng) * step;
    for (size_t k = 0; k < g->n; k++)
        genes[k] = even ? (size_t)(off + step * (double)k) % g->s->n : mp__rng_below(&g->rng, g->s->n);
    repair(g, genes);
}

static size_t tournament(ga *g, const double *fit, size_t P)
{
    size_t best = mp__rng_below(&g->rng, P);
    for (int k = 1; k < 3; k++) {
        size_t c = mp__rng_below(&g->rng, P);
        if (fit[c] < fit[best]) best = c;
    }
    return best;
}

static void mutate(ga *g, size_t *genes)
{
    double pm = 1.5 / (double)g->n;
    for (size_t k = 0; k < g->n; k++) {
        if (mp__rng_unit(&g->rng) >= pm) continue;
        if (mp__rng_unit(&g->rng) < 0.1) {
            genes[k] = mp__rng_below(&g->rng, g->s->n);
            continue;
        }
        size_t r = g->s->ring[genes[k]], m = g->s->ring_off[r + 1] - g->s->ring_off[r];
        double sigma = fmax(1.0, (double)m / (4.0 * (double)g->n)), u = mp__rng_unit(&g->rng);
        long mag = 1 + (long)(u * u * u * 3 * sigma);
        genes[k] = slide(g->s, genes[k], mp__rng_unit(&g->rng) < 0.5 ? -mag : mag);
    }
}

/* Local search along the boundary: for each site in turn, tries slides of
 * 1, 2, 4, ... samples either way along its ring and keeps the best one
 * that lowers the objective; passes repeat until none helps or the budget
 * of evaluations is spent.  genes[] and *best are updated in place. */
static int refine(ga *g, size_t *genes, double *best, long budget, const mp_ctx *ctx, mp_error *err)
{
    size_t *trial = malloc(sizeof *trial * g->n);
    if (!trial) return mp__seterr(err, MP_ENOMEM, "out of memory in the refinement");
    long reach = (long)fmax(1.0, (double)g->s->n / (2.0 * (double)g->n)), start = g->evals;
    int rc = MP_OK, improved = 1;
    while (improved && g->evals - start < budget) {
        improved = 0;
        if ((rc = mp__interrupted(ctx, err)) != MP_OK) break;
        for (size_t k = 0; k < g->n && g->evals - start < budget; k++) {
            size_t best_pos = genes[k];
            double best_f = *best;
            memcpy(trial, genes, sizeof *trial * g->n);
            for (long step = 1; step <= reach; step *= 2) {
                for (int dir = -1; dir <= 1; dir += 2) {
                    trial[k] = slide(g->s, genes[k], dir * step);
                    int clash = 0;
                    for (size_t j = 0; j < g->n; j++) clash |= j != k && trial[j] == trial[k];
                    if (clash) continue;
                    double f = fitness(g, trial);
                    if (f < best_f) best_f = f, best_pos = trial[k];
                }
            }
            if (best_f < *best * (1 - 1e-12)) {
                genes[k] = best_pos;
                *best = best_f;
                improved = 1;
            }
        }
    }
    free(trial);
    qsort(genes, g->n, sizeof *genes, cmp_size);
    return rc;
}

/* One generation: elites, then children by tournament, crossover, mutation. */
static void breed(ga *g, const size_t *pop, const double *fit, const size_t *rank, size_t P, size_t *next)
{
    size_t n = g->n, elite = P / 16 ? P / 16 : 1;
    for (size_t k = 0; k < elite; k++) memcpy(next + k * n, pop + rank[k] * n, sizeof *next * n);
    for (size_t k = elite; k < P; k++) {
        const size_t *a = pop + tournament(g, fit, P) * n, *b = pop + tournament(g, fit, P) * n;
        size_t *c = next + k * n, cut = n > 1 ? 1 + mp__rng_below(&g->rng, n - 1) : n;
        if (mp__rng_unit(&g->rng) >= 0.9) cut = n;
        memcpy(c, a, sizeof *c * cut);
        memcpy(c + cut, b + cut, sizeof *c * (n - cut));
        mutate(g, c);
        repair(g, c);
    }
}


/* rank[] = population indices by fitness, ties by index. */
static void rank_pop(const double *fit, size_t P, size_t *rank)
{
    for (size_t i = 0; i < P; i++) {
        size_t j = i;
        while (j > 0 && (fit[rank[j - 1]] > fit[i] || (fit[rank[j - 1]] == fit[i] && rank[j - 1] > i)))
            rank[j] = rank[j - 1], j--;
        rank[j] = i;
    }
}

int mp__place(const mp__layer *l, const mp__bindex *bi, const mp__samples *s, size_t n,
              const mp_params *p, const mp_ctx *ctx, mp__generation_fn cb, void *cb_user,
              mp__placement *out, mp_error *err)
{
    size_t P = (size_t)p->population;
    ga g = {s, NULL, n, malloc(sizeof(mp_pt) * n), malloc(sizeof(double) * n), calloc(s->n, 1), {{0}}, 0, 0};
    size_t *pop = malloc(sizeof *pop * P * n), *next = malloc(sizeof *next * P * n);
    size_t *rank = malloc(sizeof *rank * P);
    double *fit = malloc(sizeof *fit * P), *nfit = malloc(sizeof *nfit * P);
    int rc = MP_OK;
    memset(out, 0, sizeof *out);
    out->genes = malloc(sizeof *out->genes * n);
    if (!g.pts || !g.areas || !g.used || !pop || !next || !rank || !fit || !nfit || !out->genes ||
        mp__cellarea_create(l, bi, n, &g.eval) != MP_OK) {
        rc = mp__seterr(err, MP_ENOMEM, "out of memory in the placement");
        goto out;
    }
    mp__rng_seed(&g.rng, p->seed ^ 0x706c616365ULL); /* a stream of its own */
    for (size_t k = 0; k < P; k++) {
        init_one(&g, pop + k * n, k < (P + 3) / 4);
        fit[k] = fitness(&g, pop + k * n);
    }
    rank_pop(fit, P, rank);
    double best = fit[rank[0]];
    int stall = 0, gen = 0;
    for (gen = 0; gen < p->generations && stall < p->stall; gen++) {
        if ((rc = mp__interrupted(ctx, err)) != MP_OK) goto out;
        breed(&g, pop, fit, rank, P, next);
        for (size_t k = 0; k < P; k++) nfit[k] = fitness(&g, next + k * n);
        size_t *t = pop;
        pop = next, next = t;
        double *tf = fit;
        fit = nfit, nfit = tf;
        rank_pop(fit, P, rank);
        if (fit[rank[0]] < best * (1 - 1e-9))
            stall = 0;
        else
            stall++;
        best = fmin(best, fit[rank[0]]);
        if (cb) cb(cb_user, gen + 1, p->generations, best);
    }
    memcpy(out->genes, pop + rank[0] * n, sizeof *out->genes * n);
    out->ga_objective = best;
    out->generations = gen;
    if (p->refine && n > 1) {
        long budget = 5000 + 100 * (long)n;
        if ((rc = refine(&g, out->genes, &best, budget, ctx, err)) != MP_OK) goto out;
    }
    out->objective = best;
    out->n = n;
out:
    out->evaluations = g.evals;
    out->fallbacks = g.fallbacks;
    if (rc != MP_OK) {
        free(out->genes);
        out->genes = NULL;
    }
    mp__cellarea_free(g.eval);
    free(g.pts);
    free(g.areas);
    free(g.used);
    free(pop);
    free(next);
    free(rank);
    free(fit);
    free(nfit);
    return rc;
}
