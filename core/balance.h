/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * balance.h - weights that make the cells of a region equal in area.
 *
 * With fixed sites, a cell's area depends on the weights w of the power
 * distance |x - p|^2 - w (faces.h).  Raising w_k by dw moves the border
 * with cell j by dw / (2 |p_k - p_j|) towards j, so dA_k / dw_j =
 * -L_kj / (2 |p_k - p_j|) for a border of length L_kj, and dA_k / dw_k is
 * minus the sum of the others: a weighted graph Laplacian.  Damped Newton
 * steps on A(w) = target (Kitagawa, Merigot and Thibert, 2019) move the
 * weights; a step is kept when it lowers the sum of squared relative
 * errors, else halved.  Such weights exist for any targets (Aurenhammer,
 * Hoffmann and Aronov, 1998).  The cells stay connected and in their region
 * whatever the weights: they are made as faces.h says.
 */
#ifndef MP_BALANCE_H
#define MP_BALANCE_H

#include "medialpart.h"

/* The cells for weights w: areas[n] and the Jacobian J[k * n + j] =
 * dA_k / dw_j; returns 0, or -1 on failure (the evaluator keeps its
 * error). */
typedef int (*mp__balance_eval)(void *user, const double *w, double *areas, double *J);

/* max/min - 1 of areas a[n] over their targets (HUGE_VAL when a cell is
 * empty): what the balance brings under its tolerance. */
double mp__balance_spread(const double *a, size_t n, const double *target);

/* J from the border lengths L[k * n + j] (mm) of a power diagram of the
 * sites pt: the weighted Laplacian of the module comment. */
void mp__balance_laplacian(const double *L, const mp_pt *pt, size_t n, double *J);

/* Runs up to max_iter Newton steps for the n sites at pt[], aiming at area
 * target[k] for cell k (they add up to the region's area), until the
 * max/min of area / target <= 1 + tol.  w[n] holds the starting
 * weights (mm^2) and gets the best found (by max/min), areas[n] its
 * cells' areas.  The evaluator's last call need not be for the returned
 * weights.  Returns the number of steps taken, -1 when memory runs out or
 * the evaluator fails. */
int mp__balance(mp__balance_eval eval, void *user, const mp_pt *pt, size_t n, const double *target, int max_iter,
                double tol, double *w, double *areas);

#endif
