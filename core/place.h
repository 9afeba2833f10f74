/*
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

#include "cells.h"
#include "sample.h"

typedef struct mp__placement {
    size_t *genes;      /* N sample indices, ascending (caller frees) */
    size_t n;
    double objective;   /* of the returned genes, mm^4 (fast areas) */
    double ga_objective;/* best objective when the GA stopped */
    int generations;    /* generations run */
    long evaluations;   /* fitness evaluations, GA and refinement */
    long fallbacks;     /* evaluations that needed the clipping fallback */
} mp__placement;

/* Called once per generation with the best objective so far. */
typedef void (*mp__generation_fn)(void *user, int generation, int generations, double best);

/* Places n sites (1 <= n <= s->n).  Returns MP_OK with out filled, or
 * MP_ENOMEM / MP_ECANCELED / MP_EDEADLINE with err filled. */
int mp__place(const mp__layer *l, const mp__bindex *bi, const mp__samples *s, size_t n,
              const mp_params *p, const mp_ctx *ctx, mp__generation_fn cb, void *cb_user,
              mp__placement *out, mp_error *err);

/* The objective N * sum (B - mean)^2 of n areas. */
double mp__imbalance_objective(const double *areas, size_t n);

#endif
