/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * select.h - greedy disk-cover selection of MAT vertices (robot count).
 *
 * S starts empty; each round adds argmax f(v) = |A(v) \ ∪_{u∈S} A(u)|
 * (exact, disks.h).  Gains within a relative MP_SELECT_TIE_TOL of the
 * round's best are ties, broken by a geometric rule that does not depend
 * on how the layer was listed or sampled, nor on any seed:
 *   1. the higher degree (mat.h: pieces of boundary the disk touches);
 *   2. in the first round the centre nearest the layer's centroid, later
 *      the centre farthest from the centres already chosen;
 *   3. the least x, then the least y (only mirror images get this far).
 * A chosen vertex of degree <= 2 is then moved along its edges of the
 * medial axis, by golden-section search, to where the rule that chose it
 * is best: its gain, or on a plateau of tied gains its distance to the
 * chosen centres (the sampled axis has vertices only every half spacing;
 * later gains depend on where the earlier disks sit).
 * The order of picks does not depend on alpha, only where it stops does:
 * the whole order is computed once (until no vertex gains area or the
 * next pick would exceed the robot cap), the selection for alpha is its
 * prefix of picks whose gain ratio f(v_k)/f(v_1) is at least alpha, and
 * N = the sum of the selected degrees.  Lazy greedy (stale gains are upper
 * bounds, since f only falls as S grows) selects exactly what naive greedy
 * selects; both are available so tests can show it.
 */
#ifndef MP_SELECT_H
#define MP_SELECT_H

#include "mat.h"

/* Gains this close to the round's best (relative) are ties: the sampled
 * medial axis puts equal disks (a bar of constant width) at radii that
 * differ by about (spacing / width)^2, well below this. */
#define MP_SELECT_TIE_TOL 1e-2

/* A vertex whose gain ratio falls below this is never selected (it would
 * add under 5 % of the first disk's area; the paper works at 0.1 to 0.3):
 * the order ends there, and any alpha below it acts as this value.  It
 * also bounds the work of computing the whole alpha curve. */
#define MP_SELECT_MIN_RATIO 5e-2

typedef enum mp__stop {
    MP_STOP_ALPHA,      /* the next gain ratio fell below alpha */
    MP_STOP_CAP,        /* the next vertex would exceed max_robots */
    MP_STOP_EXHAUSTED,  /* no vertex left that gains area */
} mp__stop;

typedef struct mp__selection {
    mp_pick *picks;   /* the whole greedy order (nall picks) */
    size_t nall;
    int *robots_at;   /* robots_at[k]: N with the first k + 1 picks */
    mp__stop end;     /* why the whole order ended (CAP or EXHAUSTED) */
    double end_f, end_ratio;   /* the candidate that ended it (0 if none) */
    size_t n;         /* picks selected for alpha: a prefix */
    int robots;       /* N */
    int capped;       /* the cap limited N */
    mp__stop stop;
    double next_f, next_ratio; /* the candidate that stopped it (0 if none) */
    long evaluations;          /* gain evaluations made */
} mp__selection;

/* Runs the selection on m (its degree cache fills in).  cap = max robots
 * (0 = MP_MAX_ROBOTS); centroid = the layer's area centroid (tie rule 2).
 * lazy selects the algorithm (same answer).  Returns MP_OK with sel filled
 * (free with mp__selection_clear), or MP_ENOMEM / MP_ECANCELED /
 * MP_EDEADLINE. */
int mp__select(mp__mat *m, mp_pt centroid, double alpha, int cap, int lazy, const mp_ctx *ctx,
               mp__selection *sel, mp_error *err);

/* Sets the selected prefix of sel for another alpha (sel->n, robots,
 * capped, stop, next_*). */
void mp__select_cut(mp__selection *sel, double alpha);

/* The robot count over alpha in (0, 1] as steps in ascending alpha: writes
 * at most sel->nall steps to out and returns how many. */
size_t mp__select_curve(const mp__selection *sel, mp_alpha_step *out);

/* How far alpha may move, up or down, before the selection changes
 * (HUGE_VAL when it never does). */
double mp__select_margin(const mp__selection *sel, double alpha);

void mp__selection_clear(mp__selection *sel);

#endif
