/*
 * balance.c - Newton steps on the weights of the cells (balance.h).
 */
#include "balance.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "error.h"

/* Sum of squared relative errors: what a step must lower. */
static double merit(const double *a, size_t n, double target)
{
    double m = 0;
    for (size_t k = 0; k < n; k++) m += (a[k] / target - 1) * (a[k] / target - 1);
    return m;
}

/* max/min - 1 of the areas. */
static double spread(const double *a, size_t n)
{
    double lo = HUGE_VAL, hi = 0;
    for (size_t k = 0; k < n; k++) lo = fmin(lo, a[k]), hi = fmax(hi, a[k]);
    return lo > 0 ? hi / lo - 1 : HUGE_VAL;
}

/* Solves the n x n system H x = b (H row-major, overwritten) by Gaussian
 * elimination with partial pivoting; rows whose pivot vanishes get x = 0
 * (a cell with no border moves nothing).  b becomes x; piv is n scratch. */
static void solve(double *H, double *b, size_t n, size_t *piv)
{
    for (size_t c = 0; c < n; c++) {
        size_t best = c;
        for (size_t r = c + 1; r < n; r++)
            if (fabs(H[r * n + c]) > fabs(H[best * n + c])) best = r;
        piv[c] = best;
        if (best != c) {
            for (size_t k = 0; k < n; k++) {
                double t = H[c * n + k];
                H[c * n + k] = H[best * n + k];
                H[best * n + k] = t;
            }
            double t = b[c];
            b[c] = b[best];
            b[best] = t;
        }
        double d = H[c * n + c];
        if (fabs(d) < 1e-300) continue;
        for (size_t r = c + 1; r < n; r++) {
            double m = H[r * n + c] / d;
            if (m == 0) continue;
            for (size_t k = c; k < n; k++) H[r * n + k] -= m * H[c * n + k];
            b[r] -= m * b[c];
        }
    }
    for (size_t c = n; c-- > 0;) {
        double v = b[c];
        for (size_t k = c + 1; k < n; k++) v -= H[c * n + k] * b[k];
        b[c] = fabs(H[c * n + c]) < 1e-300 ? 0 : v / H[c * n + c];
    }
}

int mp__balance(mp__faces *f, size_t part, const size_t *site, const mp_pt *pt, size_t n, double target, int max_iter,
                double tol, double *w, int *owner, double *areas)
{
    size_t nf = mp__faces_count(f);
    int steps = 0;
    double *L = malloc(sizeof *L * n * n), *H = malloc(sizeof *H * n * n), *x = malloc(sizeof *x * n);
    double *tw = malloc(sizeof *tw * n), *ta = malloc(sizeof *ta * n); /* a trial */
    double *cw = malloc(sizeof *cw * n), *ca = malloc(sizeof *ca * n); /* the current iterate */
    int *town = malloc(sizeof *town * nf), *cown = malloc(sizeof *cown * nf);
    size_t *piv = malloc(sizeof *piv * n);
    if (!L || !H || !x || !tw || !ta || !cw || !ca || !town || !cown || !piv) {
        steps = -1;
        goto out;
    }
    mp__faces_grow(f, part, site, w, n, owner, areas); /* owner, areas, w: the best so far (by max/min) */
    memcpy(cw, w, sizeof *w * n), memcpy(ca, areas, sizeof *ca * n), memcpy(cown, owner, sizeof *cown * nf);
    double err = spread(areas, n), m0 = merit(ca, n, target);
    while (steps < max_iter && err > tol) {
        mp__faces_borders(f, cown, n, L);
        memset(H, 0, sizeof *H * n * n);
        for (size_t k = 0; k < n; k++) {
            x[k] = target - ca[k];
            for (size_t j = 0; j < n; j++) {
                if (j == k || L[k * n + j] <= 0) continue;
                double d = fmax(mp__len(pt[k].x - pt[j].x, pt[k].y - pt[j].y), 1e-9);
                double c = (L[k * n + j] + L[j * n + k]) / 2 / (2 * d); /* the border moves by dw / 2d */
                H[k * n + j] -= c;
                H[k * n + k] += c;
            }
        }
        for (size_t k = 0; k < n; k++) H[k * n + k] += 1e-12 * (H[k * n + k] + 1); /* the gauge: sum of weights */
        solve(H, x, n, piv);
        int moved = 0;
        for (double t = 1; t > 1.0 / 64 && !moved; t /= 2) { /* damped: the first step that lowers the merit */
            for (size_t k = 0; k < n; k++) tw[k] = cw[k] + t * x[k];
            mp__faces_grow(f, part, site, tw, n, town, ta);
            double m = merit(ta, n, target);
            if (m < m0) {
                moved = 1, m0 = m;
                memcpy(cw, tw, sizeof *cw * n), memcpy(ca, ta, sizeof *ca * n), memcpy(cown, town, sizeof *cown * nf);
                double e = spread(ca, n);
                if (e < err) { /* the best so far */
                    err = e;
                    memcpy(w, cw, sizeof *w * n), memcpy(areas, ca, sizeof *areas * n);
                    memcpy(owner, cown, sizeof *owner * nf);
                }
            }
        }
        steps++;
        if (!moved) break;
    }
out:
    free(L), free(H), free(x), free(tw), free(ta), free(cw), free(ca), free(town), free(cown), free(piv);
    return steps;
}
