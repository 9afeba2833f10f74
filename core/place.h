/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * place.h - placement of N robot sites on the boundary (paper section 4.3).
 *
 * The design space is the set of boundary samples (genes = sample indices,
 * a solution is N distinct samples); the objective is
 * sum_{m<n} (B_m - B_n)^2 = N^2 Var(B) over the cell areas B (mm^4).  A
 * genetic algorithm (tournament selection, one-point crossover on the
 * sites sorted along the boundary, mutation that slides a site along its
 * ring or, rarely, jumps, elitism, early stop after `stall` generations
 * without improvement) is followed, when params->refine is set, by a
 * pattern search that slides one site at a time along its ring with
 * halving steps.  Everything is seeded: same input, same answer.
 */
#ifndef MP_PLACE_H
#define MP_PLACE_H

#include "faces.h"
#include "sample.h"

typedef struct mp__placement {
    size_t *genes;      /* N sample indices, ascending (caller frees) */
    size_t n;
    double objective;   /* of the returned genes, mm^4 */
    double ga_objective;/* best objective when the GA stopped */
    int generations;    /* generations run */
    long evaluations;   /* fitness evaluations, GA and refinement */
} mp__placement;

/* Called once per generation with the best objective so far. */
typedef void (*mp__generation_fn)(void *user, int generation, int generations, double best);

/* A warm start: sample indices in [lo, hi) (at most n; the rest are
 * chosen at random) that the first island starts from, for example the
 * previous layer's sites.  The warm island's answer is kept unless another
 * island's objective is below MP_PLACE_WARM_KEEP times its own; with a
 * site for every robot, the warm sites themselves are the answer unless
 * the island's objective is below MP_PLACE_WARM_KEEP times theirs. */
typedef struct mp__warm {
    const size_t *genes;
    size_t n;
} mp__warm;

#define MP_PLACE_WARM_KEEP 0.5

/* Places n sites on the samples [lo, hi) of s (all the rings of layer
 * polygon `region`, the first its outer ring; 2 <= n <= hi - lo), the cells
 * made of faces (built from the same samples), from warm when not NULL.
 * Returns MP_OK with out filled, or MP_ENOMEM / MP_ECANCELED /
 * MP_EDEADLINE with err filled. */
int mp__place(mp__faces *faces, const mp__samples *s, size_t region, size_t lo, size_t hi, size_t n,
              const mp_params *p, const mp_ctx *ctx, const mp__warm *warm, mp__generation_fn cb, void *cb_user,
              mp__placement *out, mp_error *err);

/* Fitness evaluations the refinement spends at most (all islands). */
long mp__place_refine_budget(void);

/* The objective N * sum (B - mean)^2 of n areas. */
double mp__imbalance_objective(const double *areas, size_t n);

#endif
