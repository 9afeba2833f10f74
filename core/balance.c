/*
 * balance.c - Newton steps on the weights of the cells (balance.h).
 */
#include "balance.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"
#include "validate.h"

/* Sum of squared relative errors: what a step must lower. */
static double merit(const double *a, size_t n, const double *target)
{
    double m = 0;
    for (size_t k = 0; k < n; k++) m += (a[k] / target[k] - 1) * (a[k] / target[k] - 1);
    return m;
}

double mp__balance_spread(const double *a, size_t n, const double *target)
{
    double lo = HUGE_VAL, hi = 0;
    for (size_t k = 0; k < n; k++) lo = fmin(lo, a[k] / target[k]), hi = fmax(hi, a[k] / target[k]);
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

/* The Jacobian of the power diagram's areas by the weights from its
 * borders (balance.h). */
void mp__balance_laplacian(const double *L, const mp_pt *pt, size_t n, double *J)
{
    memset(J, 0, sizeof *J * n * n);
    for (size_t k = 0; k < n; k++)
        for (size_t j = 0; j < n; j++) {
            if (j == k || L[k * n + j] + L[j * n + k] <= 0) continue;
            double d = fmax(mp__len(pt[k].x - pt[j].x, pt[k].y - pt[j].y), 1e-12);
            double c = (L[k * n + j] + L[j * n + k]) / 2 / (2 * d); /* the border moves by dw / 2d */
            J[k * n + j] -= c;
            J[k * n + k] += c;
        }
}

int mp__balance(mp__balance_eval eval, void *user, const mp_pt *pt, size_t n, const double *target, int max_iter,
                double tol, double *w, double *areas)
{
    (void)pt;
    int steps = 0;
    double *J = malloc(sizeof *J * n * n), *tJ = malloc(sizeof *tJ * n * n), *H = malloc(sizeof *H * n * n);
    double *x = malloc(sizeof *x * n);
    double *tw = malloc(sizeof *tw * n), *ta = malloc(sizeof *ta * n); /* a trial */
    double *cw = malloc(sizeof *cw * n), *ca = malloc(sizeof *ca * n); /* the current iterate */
    size_t *piv = malloc(sizeof *piv * n);
    if (!J || !tJ || !H || !x || !tw || !ta || !cw || !ca || !piv || eval(user, w, areas, J)) {
        steps = -1;
        goto out;
    }
    memcpy(cw, w, sizeof *w * n), memcpy(ca, areas, sizeof *ca * n); /* w, areas: the best so far (by max/min) */
    double err = mp__balance_spread(areas, n, target), m0 = merit(ca, n, target);
    while (steps < max_iter && err > tol) {
        memcpy(H, J, sizeof *H * n * n);
        for (size_t k = 0; k < n; k++) {
            x[k] = target[k] - ca[k];
            H[k * n + k] += 1e-12 * (fabs(H[k * n + k]) + 1); /* the gauge: sum of weights */
        }
        solve(H, x, n, piv);
        int moved = 0;
        for (double t = 1; t > 1.0 / 256 && !moved; t /= 2) { /* damped: the first step that lowers the merit */
            for (size_t k = 0; k < n; k++) tw[k] = cw[k] + t * x[k];
            if (eval(user, tw, ta, tJ)) {
                steps = -1;
                goto out;
            }
            double m = merit(ta, n, target);
            if (m < m0) {
                moved = 1, m0 = m;
                memcpy(cw, tw, sizeof *cw * n), memcpy(ca, ta, sizeof *ca * n), memcpy(J, tJ, sizeof *J * n * n);
                double e = mp__balance_spread(ca, n, target);
                if (e < err) { /* the best so far */
                    err = e;
                    memcpy(w, cw, sizeof *w * n), memcpy(areas, ca, sizeof *areas * n);
                }
            }
        }
        steps++;
        if (!moved) break;
    }
out:
    free(J), free(tJ), free(H), free(x), free(tw), free(ta), free(cw), free(ca), free(piv);
    return steps;
}
