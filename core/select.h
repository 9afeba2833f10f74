/*
 * select.h - greedy disk-cover selection of MAT vertices (robot count).
 *
 * S starts empty; each round adds argmax f(v) = |A(v) \ ∪_{u∈S} A(u)|
 * (exact, disks.h).  Ties (within a relative MP_SELECT_TIE_TOL) go to the
 * higher degree, then to a seeded random order.  Selection stops before
 * v_k when f(v_k)/f(v_1) < alpha, when adding v_k would push N past the
 * cap, or when no vertex gains area.  N = sum of the selected degrees.
 * Lazy greedy (stale gains are upper bounds, since f only falls as S grows)
 * selects exactly what naive greedy selects; both are available so tests
 * can show it.
 */
#ifndef MP_SELECT_H
#define MP_SELECT_H

#include "mat.h"

#define MP_SELECT_TIE_TOL 1e-9

typedef enum mp__stop {
    MP_STOP_ALPHA,      /* the next gain ratio fell below alpha */
    MP_STOP_CAP,        /* the next vertex would exceed max_robots */
    MP_STOP_EXHAUSTED,  /* no vertex left that gains area */
} mp__stop;

typedef struct mp__selection {
    mp_pick *picks;   /* in selection order */
    size_t n;
    int robots;       /* N */
    int capped;       /* the cap limited N */
    mp__stop stop;
    double next_f, next_ratio; /* the candidate that stopped it (0 if none) */
    long evaluations;          /* gain evaluations made */
} mp__selection;

/* Runs the selection on m.  cap = max robots (0 = MP_MAX_ROBOTS).  lazy
 * selects the algorithm (same answer).  Returns MP_OK with sel filled (free
 * sel->picks), or MP_ENOMEM / MP_ECANCELED / MP_EDEADLINE. */
int mp__select(const mp__mat *m, double alpha, int cap, uint64_t seed, int lazy, const mp_ctx *ctx,
               mp__selection *sel, mp_error *err);

#endif
