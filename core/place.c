/*
 * place.c - genetic algorithm and boundary refinement (place.h).
 */
#include "place.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"
#include "rng.h"

/* The GA runs as this many independent islands (restarts), each for
 * generations / MP_PLACE_ISLANDS generations; the best of each is refined
 * and the best refined one wins.  The basin a run falls into early matters
 * more than its length (measured: 50 generations do as well as 200). */
#define MP_PLACE_ISLANDS 4

/* The GA's operators (textbook values, not tuned: changing them moves
 * every golden result; the islands and the refinement matter more):
 * genes mutated per child on average (rate MUTATE / n); the share of
 * mutations that jump anywhere on the region's boundary (the others slide
 * along it, by up to SLIDE x max(1, ring samples / (4 n)) samples, small
 * slides likelier); the share of children made by one-point crossover
 * (the others copy their first parent); 1 / ELITE of the population kept
 * as it is; parents chosen as the best of TOURNAMENT. */
#define MP_PLACE_MUTATE 1.5
#define MP_PLACE_JUMP 0.1
#define MP_PLACE_SLIDE 3
#define MP_PLACE_CROSSOVER 0.9
#define MP_PLACE_ELITE 16
#define MP_PLACE_TOURNAMENT 3

/* Fitness evaluations of the refinement, all islands together, at most
 * (times 64 / n above 64 sites, where each costs more). */
#define MP_PLACE_REFINE_MAX 1000

typedef struct ga {
    const mp__samples *s;
    mp__faces *faces;
    size_t region;     /* the layer polygon placed */
    size_t lo, hi;     /* its samples: genes are in [lo, hi) */
    size_t first_outer, outer_n; /* the region's outer ring: samples */
    size_t n;          /* sites */
    int *owner;        /* scratch: the faces' cells */
    double *areas;     /* scratch */
    char *used;        /* s->n marks, all zero between uses */
    mp__rng rng;
    long evals;
} ga;

long mp__place_refine_budget(void)
{
    return MP_PLACE_REFINE_MAX;
}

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
    mp__faces_grow(g->faces, g->region, genes, NULL, g->n, g->owner, g->areas);
    g->evals++;
    return mp__imbalance_objective(g->areas, g->n);
}

static int cmp_size(const void *a, const void *b)
{
    size_t x = *(const size_t *)a, y = *(const size_t *)b;
    return x < y ? -1 : x > y;
}

/* A random sample of the region. */
static size_t any_sample(ga *g)
{
    return g->lo + mp__rng_below(&g->rng, g->hi - g->lo);
}

/* Replaces repeated genes by random unused samples, then sorts. */
static void repair(ga *g, size_t *genes)
{
    for (size_t k = 0; k < g->n; k++) {
        while (g->used[genes[k]]) genes[k] = any_sample(g);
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

/* Starting solutions: kind 0 random samples of the region; kind 1 evenly
 * spaced along all its rings end to end, kind 2 along its outer ring only
 * (an annulus balances best with every site outside), both with a random
 * offset. */
static void init_one(ga *g, size_t *genes, int kind)
{
    size_t span = kind == 2 ? g->outer_n : g->hi - g->lo, base = kind == 2 ? g->first_outer : g->lo;
    double step = (double)span / (double)g->n, off = mp__rng_unit(&g->rng) * step;
    for (size_t k = 0; k < g->n; k++)
        genes[k] = kind == 0 ? any_sample(g) : base + (size_t)(off + step * (double)k) % span;
    repair(g, genes);
}

static size_t tournament(ga *g, const double *fit, size_t P)
{
    size_t best = mp__rng_below(&g->rng, P);
    for (int k = 1; k < MP_PLACE_TOURNAMENT; k++) {
        size_t c = mp__rng_below(&g->rng, P);
        if (fit[c] < fit[best]) best = c;
    }
    return best;
}

static void mutate(ga *g, size_t *genes)
{
    double pm = MP_PLACE_MUTATE / (double)g->n;
    for (size_t k = 0; k < g->n; k++) {
        if (mp__rng_unit(&g->rng) >= pm) continue;
        if (mp__rng_unit(&g->rng) < MP_PLACE_JUMP) {
            genes[k] = any_sample(g);
            continue;
        }
        size_t r = g->s->ring[genes[k]], m = g->s->ring_off[r + 1] - g->s->ring_off[r];
        double sigma = fmax(1.0, (double)m / (4.0 * (double)g->n)), u = mp__rng_unit(&g->rng);
        long mag = 1 + (long)(u * u * u * MP_PLACE_SLIDE * sigma);
        genes[k] = slide(g->s, genes[k], mp__rng_unit(&g->rng) < 0.5 ? -mag : mag);
    }
}

/* Solves (A + lam diag(A)) x = b in place (b becomes x) by Cholesky;
 * A is n x n symmetric positive semi-definite, row-major, overwritten.
 * Returns 0, or -1 when the damped matrix is not positive definite. */
static int solve_damped(double *A, double *b, size_t n, double lam)
{
    double top = 0;
    for (size_t i = 0; i < n; i++) top = fmax(top, A[i * n + i]);
    for (size_t i = 0; i < n; i++) A[i * n + i] += lam * (A[i * n + i] + 1e-9 * top) + 1e-300;
    for (size_t j = 0; j < n; j++) {
        double d = A[j * n + j];
        for (size_t k = 0; k < j; k++) d -= A[j * n + k] * A[j * n + k];
        if (!(d > 0)) return -1;
        d = sqrt(d);
        A[j * n + j] = d;
        for (size_t i = j + 1; i < n; i++) {
            double v = A[i * n + j];
            for (size_t k = 0; k < j; k++) v -= A[i * n + k] * A[j * n + k];
            A[i * n + j] = v / d;
        }
    }
    for (size_t i = 0; i < n; i++) { /* L y = b */
        for (size_t k = 0; k < i; k++) b[i] -= A[i * n + k] * b[k];
        b[i] /= A[i * n + i];
    }
    for (size_t i = n; i-- > 0;) { /* L^T x = y */
        for (size_t k = i + 1; k < n; k++) b[i] -= A[k * n + i] * b[k];
        b[i] /= A[i * n + i];
    }
    return 0;
}

/* 1 if site k of genes coincides with another site. */
static int clashes(const size_t *genes, size_t n, size_t k)
{
    for (size_t j = 0; j < n; j++)
        if (j != k && genes[j] == genes[k]) return 1;
    return 0;
}

typedef struct lm {
    double *J, *A, *x, *B; /* Jacobian n x n (dB_i / ds_k, per sample), normal matrix, step, areas */
    size_t *trial;
} lm;

/* Levenberg-Marquardt's damping: its start, the factor a refused step
 * raises it by, the factor an accepted one lowers it by (after undoing
 * that try's raise), its floor, and the tries per iteration.  Chosen when
 * the refinement was written (not tuned since: the GA's basin matters
 * more, MP_PLACE_ISLANDS). */
#define MP_PLACE_LM_START 1e-3
#define MP_PLACE_LM_RAISE 4.0
#define MP_PLACE_LM_LOWER 3.0
#define MP_PLACE_LM_FLOOR 1e-7
#define MP_PLACE_LM_TRIES 8

/* Jacobian of the cell areas with respect to sliding each site by one
 * sample (central differences; one-sided next to another site). */
static void jacobian(ga *g, const size_t *genes, lm *w)
{
    size_t n = g->n;
    for (size_t k = 0; k < n; k++) {
        double span = 0;
        memcpy(w->trial, genes, sizeof *w->trial * n);
        for (size_t i = 0; i < n; i++) w->J[i * n + k] = 0;
        for (int dir = -1; dir <= 1; dir += 2) {
            w->trial[k] = slide(g->s, genes[k], dir);
            if (clashes(w->trial, n, k)) continue;
            fitness(g, w->trial);
            for (size_t i = 0; i < n; i++) w->J[i * n + k] += dir * (g->areas[i] - w->B[i]);
            span += 1;
        }
        for (size_t i = 0; i < n && span > 0; i++) w->J[i * n + k] /= span;
    }
}

/* Levenberg-Marquardt on the equal-area equations B(s) = mean: each
 * iteration measures the Jacobian (2N evaluations), solves the damped
 * normal equations for a step in samples, rounds it, and keeps it when the
 * objective falls (else raises the damping).  Stops when the rounded step
 * is zero, nothing helps, or the budget is spent. */
static int levenberg_marquardt(ga *g, size_t *genes, double *best, long budget, const mp_ctx *ctx, mp_error *err)
{
    size_t n = g->n;
    lm w = {malloc(sizeof(double) * n * n), malloc(sizeof(double) * n * n), malloc(sizeof(double) * n),
            malloc(sizeof(double) * n), malloc(sizeof(size_t) * n)};
    int rc = MP_OK;
    if (!w.J || !w.A || !w.x || !w.B || !w.trial) {
        rc = mp__seterr(err, MP_ENOMEM, "out of memory in the refinement");
        goto out;
    }
    long start = g->evals, reach = (long)fmax(1.0, (double)(g->hi - g->lo) / (2.0 * (double)n));
    double f0 = fitness(g, genes), lam = MP_PLACE_LM_START;
    memcpy(w.B, g->areas, sizeof *w.B * n);
    while (g->evals - start + 2 * (long)n < budget) {
        if ((rc = mp__interrupted(ctx, err)) != MP_OK) goto out;
        jacobian(g, genes, &w);
        double mean = 0;
        for (size_t i = 0; i < n; i++) mean += w.B[i] / (double)n;
        int accepted = 0;
        for (int tries = 0; tries < MP_PLACE_LM_TRIES && !accepted; tries++, lam *= MP_PLACE_LM_RAISE) {
            for (size_t a = 0; a < n; a++) { /* A = J^T J, x = -J^T r */
                w.x[a] = 0;
                for (size_t i = 0; i < n; i++) w.x[a] -= w.J[i * n + a] * (w.B[i] - mean);
                for (size_t b = 0; b <= a; b++) {
                    double v = 0;
                    for (size_t i = 0; i < n; i++) v += w.J[i * n + a] * w.J[i * n + b];
                    w.A[a * n + b] = w.A[b * n + a] = v;
                }
            }
            if (solve_damped(w.A, w.x, n, lam)) continue;
            int moved = 0;
            memcpy(w.trial, genes, sizeof *w.trial * n);
            for (size_t k = 0; k < n; k++) {
                long d = lround(fmax(-(double)reach, fmin((double)reach, w.x[k])));
                if (d == 0) continue;
                w.trial[k] = slide(g->s, genes[k], d);
                moved = 1;
            }
            for (size_t k = 0; k < n; k++)
                if (w.trial[k] != genes[k] && clashes(w.trial, n, k)) w.trial[k] = genes[k];
            if (!moved) break; /* converged at this resolution */
            double f = fitness(g, w.trial);
            if (f < f0 * (1 - 1e-12)) {
                f0 = f;
                memcpy(genes, w.trial, sizeof *genes * n);
                memcpy(w.B, g->areas, sizeof *w.B * n);
                lam = fmax(lam / (MP_PLACE_LM_RAISE * MP_PLACE_LM_LOWER), MP_PLACE_LM_FLOOR); /* undo this try's raise, lower */
                accepted = 1;
            }
        }
        if (!accepted) break;
    }
    *best = f0;
out:
    free(w.J), free(w.A), free(w.x), free(w.B), free(w.trial);
    return rc;
}

/* Local search along the boundary: for each site in turn, tries slides of
 * 1, 2, 4, ... samples either way along its ring and keeps the best one
 * that lowers the objective; passes repeat until none helps or the budget
 * of evaluations is spent.  genes[] and *best are updated in place. */
static int refine(ga *g, size_t *genes, double *best, long budget, const mp_ctx *ctx, mp_error *err)
{
    size_t *trial = malloc(sizeof *trial * g->n);
    if (!trial) return mp__seterr(err, MP_ENOMEM, "out of memory in the refinement");
    long reach = (long)fmax(1.0, (double)(g->hi - g->lo) / (2.0 * (double)g->n)), start = g->evals;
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

/* One generation: elites (with their known fitness), then children by
 * tournament, crossover and mutation, evaluated into nfit. */
static void breed(ga *g, const size_t *pop, const double *fit, const size_t *rank, size_t P, size_t *next,
                  double *nfit)
{
    size_t n = g->n, elite = P / MP_PLACE_ELITE ? P / MP_PLACE_ELITE : 1;
    for (size_t k = 0; k < elite; k++) {
        memcpy(next + k * n, pop + rank[k] * n, sizeof *next * n);
        nfit[k] = fit[rank[k]]; /* known: not evaluated again */
    }
    for (size_t k = elite; k < P; k++) {
        const size_t *a = pop + tournament(g, fit, P) * n, *b = pop + tournament(g, fit, P) * n;
        size_t *c = next + k * n, cut = n > 1 ? 1 + mp__rng_below(&g->rng, n - 1) : n;
        if (mp__rng_unit(&g->rng) >= MP_PLACE_CROSSOVER) cut = n;
        memcpy(c, a, sizeof *c * cut);
        memcpy(c + cut, b + cut, sizeof *c * (n - cut));
        mutate(g, c);
        repair(g, c);
        nfit[k] = fitness(g, c);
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

/* Population buffers of one island. */
typedef struct island {
    size_t *pop, *next, *rank;
    double *fit, *nfit;
    size_t P;
} island;

/* Progress bookkeeping shared by the islands. */
typedef struct progress {
    mp__generation_fn cb;
    void *user;
    int done, total;
    double best;
} progress;

/* A warm individual: the warm genes, random samples for the rest, and
 * (mutated) a neighbour of them. */
static void init_warm(ga *g, size_t *genes, const mp__warm *warm, int mutated)
{
    for (size_t k = 0; k < g->n; k++) genes[k] = k < warm->n ? warm->genes[k] : any_sample(g);
    if (mutated) mutate(g, genes);
    repair(g, genes);
}

/* Runs one island for at most gens generations from a fresh population
 * (a quarter of it around warm, when given).  Returns MP_OK with its best
 * individual in w->pop + w->rank[0] * n. */
static int run_island(ga *g, island *w, const mp__warm *warm, int gens, int stall_max, progress *pr,
                      const mp_ctx *ctx, mp_error *err)
{
    size_t n = g->n, P = w->P;
    int rc;
    for (size_t k = 0; k < P; k++) {
        if (warm && k < (P + 3) / 4) init_warm(g, w->pop + k * n, warm, k > 0);
        else init_one(g, w->pop + k * n, k < (P + 7) / 8 ? 1 : k < (P + 3) / 4 ? 2 : 0);
        w->fit[k] = fitness(g, w->pop + k * n);
    }
    rank_pop(w->fit, P, w->rank);
    double best = w->fit[w->rank[0]];
    for (int gen = 0, stall = 0; gen < gens && stall < stall_max; gen++) {
        if ((rc = mp__interrupted(ctx, err)) != MP_OK) return rc;
        breed(g, w->pop, w->fit, w->rank, P, w->next, w->nfit);
        size_t *t = w->pop;
        w->pop = w->next, w->next = t;
        double *tf = w->fit;
        w->fit = w->nfit, w->nfit = tf;
        rank_pop(w->fit, P, w->rank);
        stall = w->fit[w->rank[0]] < best * (1 - 1e-9) ? 0 : stall + 1;
        best = fmin(best, w->fit[w->rank[0]]);
        pr->done++;
        pr->best = fmin(pr->best, best);
        if (pr->cb) pr->cb(pr->user, pr->done, pr->total, pr->best);
    }
    return MP_OK;
}

int mp__place(mp__faces *faces, const mp__samples *s, size_t region, size_t lo, size_t hi, size_t n,
              const mp_params *p, const mp_ctx *ctx, const mp__warm *warm, mp__generation_fn cb, void *cb_user,
              mp__placement *out, mp_error *err)
{
    size_t P = (size_t)p->population;
    ga g = {s, faces, region, lo, hi, lo, s->ring_off[s->ring[lo] + 1] - lo, n,
            malloc(sizeof(int) * mp__faces_count(faces)), malloc(sizeof(double) * n), calloc(s->n, 1), {{0}}, 0};
    island w = {malloc(sizeof(size_t) * P * n), malloc(sizeof(size_t) * P * n), malloc(sizeof(size_t) * P),
                malloc(sizeof(double) * P), malloc(sizeof(double) * P), P};
    size_t *cand = malloc(sizeof *cand * n);
    progress pr = {cb, cb_user, 0, p->generations, HUGE_VAL};
    int rc = MP_OK;
    memset(out, 0, sizeof *out);
    out->genes = malloc(sizeof *out->genes * n);
    if (!g.owner || !g.areas || !g.used || !w.pop || !w.next || !w.rank || !w.fit || !w.nfit || !cand || !out->genes) {
        rc = mp__seterr(err, MP_ENOMEM, "out of memory in the placement");
        goto out;
    }
    mp__rng_seed(&g.rng, p->seed ^ 0x706c616365ULL ^ (uint64_t)lo * 0x9e3779b97f4a7c15ULL); /* a stream per region */
    int per = (p->generations + MP_PLACE_ISLANDS - 1) / MP_PLACE_ISLANDS;
    long budget = (long)(MP_PLACE_REFINE_MAX * fmin(1.0, 64.0 / (double)n)) / MP_PLACE_ISLANDS; /* (dear past 64) */
    int stall = p->stall / MP_PLACE_ISLANDS > 5 ? p->stall / MP_PLACE_ISLANDS : 5;
    double best = HUGE_VAL, warm_f = HUGE_VAL;
    if (warm && warm->n == 0) warm = NULL;
    out->ga_objective = HUGE_VAL;
    int islands = warm && warm->n == n ? 1 : MP_PLACE_ISLANDS; /* a complete warm start needs no restarts */
    for (int k = 0; k < islands; k++) {
        int gens = p->generations - k * per < per ? p->generations - k * per : per;
        if ((rc = run_island(&g, &w, k == 0 ? warm : NULL, gens > 0 ? gens : 0, stall, &pr, ctx, err)) != MP_OK)
            goto out;
        memcpy(cand, w.pop + w.rank[0] * n, sizeof *cand * n);
        double f = w.fit[w.rank[0]];
        out->ga_objective = fmin(out->ga_objective, f);
        if (p->refine && n > 1) {
            if ((rc = levenberg_marquardt(&g, cand, &f, budget / 2, ctx, err)) != MP_OK) goto out;
            if ((rc = refine(&g, cand, &f, budget / 2, ctx, err)) != MP_OK) goto out;
        }
        if (warm && k == 0 && warm->n == n) { /* the warm sites themselves stand unless clearly beaten: robots */
            memcpy(w.next, warm->genes, sizeof *w.next * n); /* do not hop for a marginal gain */
            repair(&g, w.next);
            double f0 = fitness(&g, w.next);
            if (!(f < MP_PLACE_WARM_KEEP * f0)) f = f0, memcpy(cand, w.next, sizeof *cand * n);
        }
        if (warm && k == 0) warm_f = f; /* the warm island's answer stands unless clearly beaten */
        if (k == 0 || f < fmin(best, MP_PLACE_WARM_KEEP * warm_f)) {
            best = f;
            memcpy(out->genes, cand, sizeof *out->genes * n);
        }
    }
    out->generations = pr.done;
    out->objective = best;
    out->n = n;
out:
    out->evaluations = g.evals;
    if (rc != MP_OK) {
        free(out->genes);
        out->genes = NULL;
    }
    free(g.owner);
    free(g.areas);
    free(g.used);
    free(w.pop);
    free(w.next);
    free(w.rank);
    free(w.fit);
    free(w.nfit);
    free(cand);
    return rc;
}
