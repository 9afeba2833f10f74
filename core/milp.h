/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * milp.h - a layer's schedule solved exactly (core milp, internal): the
 * SafeZone formulation, start times and a big-M order binary for every
 * pair of tasks that may not run at once, the makespan minimised, with
 * GLPK (Debian's libglpk).  Its work is bounded by a count of
 * branch-and-bound nodes, not by time, so the same input gives the same
 * answer on any machine.
 *
 *   min C   s.t.  C - s_t >= d_t                         (every task)
 *                 s_a - s_b + M y_ab <= M - d_a           (a before b)
 *                 s_b - s_a - M y_ab <= -d_b              (b before a)
 *                 0 <= s_t, C <= M,  y_ab in {0, 1}
 *
 * M is an upper bound on the makespan (the heuristic's), so no optimum is
 * cut off.
 */
#ifndef MP_MILP_H
#define MP_MILP_H

#include <stddef.h>

#include "medialpart.h"

#define MP_MILP_NODES 300    /* branch-and-bound nodes per layer at most */

/* Tasks d[0 .. n) (s), pairs[k] that may not overlap, upper bound ub:
 * into start[] the best schedule found (when shorter than ub; else start
 * is left as given), *makespan, *proven (1: optimal).  MP_OK, MP_ENOMEM
 * or MP_EINTERNAL (the solver failed: start is left as given). */
int mp__milp_schedule(size_t n, const double *d, const size_t (*pairs)[2], size_t np, double ub, double *start,
                      double *makespan, int *proven, mp_error *err);

#endif
