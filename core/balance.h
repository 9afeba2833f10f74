/*
 * balance.h - weights that make the cells of a part equal in area.
 *
 * With fixed sites, a cell's area depends on the weights w of the power
 * distance |x - p|^2 - w (faces.h).  Raising w_k by dw moves the border
 * with cell j by dw / (2 |p_k - p_j|) towards j, so dA_k / dw_j =
 * -L_kj / (2 |p_k - p_j|) for a border of length L_kj, and dA_k / dw_k is
 * minus the sum of the others: a weighted graph Laplacian.  Damped Newton
 * steps on A(w) = target (Kitagawa, Merigot and Thibert, 2019) move the
 * weights; a step is kept when it lowers the sum of squared relative
 * errors, else halved.  Such weights exist for any targets (Aurenhammer,
 * Hoffmann and Aronov, 1998).  The cells stay connected and in their part
 * whatever the weights: they are made as faces.h says.
 */
#ifndef MP_BALANCE_H
#define MP_BALANCE_H

#include "faces.h"

/* Runs up to max_iter Newton steps for the n sites (face indices site[],
 * positions pt[]) of layer polygon `part`, aiming at area `target` per cell, until
 * max/min <= 1 + tol.  w[n] holds the starting weights (mm; zeros) and
 * gets the result; owner (per face) and areas[n] the cells it gives.
 * Returns the number of steps taken, -1 when memory runs out. */
int mp__balance(mp__faces *f, size_t part, const size_t *site, const mp_pt *pt, size_t n, double target, int max_iter,
                double tol, double *w, int *owner, double *areas);

#endif
