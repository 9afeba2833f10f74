/*
 * disks.c - exact uncovered area of a disk (disks.h).
 *
 * The region R = D0 \ (D1 ∪ ... ∪ Dn) is bounded by the arcs of circle 0
 * outside every Di (counter-clockwise) and by the arcs of each circle i
 * inside D0 and outside every other Dj (clockwise).  For an arc of centre c
 * and radius r from angle a to b,
 *   1/2 ∫ (x dy - y dx) = 1/2 [r^2 (b - a) + cx r (sin b - sin a) - cy r (cos b - cos a)],
 * with coordinates relative to the centre of D0 to limit cancellation.
 */
#include "disks.h"

#include <math.h>
#include <stdlib.h>

#include "errors.h"

#define TWO_PI (2 * MP_PI)

/* sqrt(x^2 + y^2) (hypot is slow; disks here are far from overflow). */
static inline double len2d(double x, double y)
{
    return sqrt(x * x + y * y);
}

typedef struct arc {
    double a, b;
} arc;

static int cmp_arc(const void *x, const void *y)
{
    double a = ((const arc *)x)->a, b = ((const arc *)y)->a;
    return a < b ? -1 : a > b;
}

/* Free parts of the arc [a0, a0 + len] once the m arcs cov[k] (centre c,
 * half-width w, stored as a = c, b = w) are removed.  Writes at most m + 1
 * arcs (absolute angles) to out and returns their count; tmp holds 2m. */
static size_t free_arcs(double a0, double len, const arc *cov, size_t m, arc *tmp, arc *out)
{
    size_t t = 0, n = 0;
    for (size_t k = 0; k < m; k++) {
        double w = cov[k].b;
        if (w >= MP_PI) return 0; /* covers the whole circle */
        double s = fmod(cov[k].a - w - a0, TWO_PI);
        if (s < 0) s += TWO_PI;
        double e = s + 2 * w;
        tmp[t++] = (arc){s, fmin(e, TWO_PI)};
        if (e > TWO_PI) tmp[t++] = (arc){0, e - TWO_PI};
    }
    qsort(tmp, t, sizeof *tmp, cmp_arc);
    double at = 0; /* relative angle up to which everything is decided */
    for (size_t k = 0; k < t && at < len; k++) {
        if (tmp[k].a > at) out[n++] = (arc){a0 + at, a0 + fmin(tmp[k].a, len)};
        at = fmax(at, tmp[k].b);
    }
    if (at < len) out[n++] = (arc){a0 + at, a0 + len};
    return n;
}

static double arc_integral(double cx, double cy, double r, arc g)
{
    return 0.5 * (r * r * (g.b - g.a) + cx * r * (sin(g.b) - sin(g.a)) - cy * r * (cos(g.b) - cos(g.a)));
}

/* Half-width of the arc of circle (r) covered by a disk of radius R whose
 * centre is at distance d (the circles cross). */
static double cover_half(double r, double R, double d)
{
    double c = (r * r + d * d - R * R) / (2 * r * d);
    return acos(c > 1 ? 1 : c < -1 ? -1 : c);
}

/* Contribution of circle i (clockwise, inside D0, outside the others). */
static double inner_arcs(const mp__disk *u, size_t m, size_t i, arc *cov, arc *tmp, arc *out)
{
    const mp__disk *di = &u[m]; /* u[m] is D0 relative to itself: centre 0 */
    const mp__disk *ci = &u[i];
    double d0 = len2d(ci->x, ci->y), a0 = 0, len = TWO_PI;
    if (d0 + ci->r > di->r) { /* crosses circle 0: only the arc inside D0 */
        double mid = atan2(-ci->y, -ci->x), w = cover_half(ci->r, di->r, d0);
        a0 = mid - w;
        len = 2 * w;
    }
    size_t nc = 0;
    for (size_t j = 0; j < m; j++) {
        if (j == i) continue;
        const mp__disk *cj = &u[j];
        double dx = cj->x - ci->x, dy = cj->y - ci->y, d = len2d(dx, dy);
        if (d + ci->r <= cj->r) {
            if (d == 0 && cj->r == ci->r && j > i) continue; /* identical: the first one counts */
            return 0;
        }
        if (d >= ci->r + cj->r || d + cj->r <= ci->r) continue;
        cov[nc++] = (arc){atan2(dy, dx), cover_half(ci->r, cj->r, d)};
    }
    size_t nf = free_arcs(a0, len, cov, nc, tmp, out);
    double sum = 0;
    for (size_t k = 0; k < nf; k++) sum -= arc_integral(ci->x, ci->y, ci->r, out[k]);
    return sum;
}

double mp__disk_gain(mp__disk d, const mp__disk *u, size_t n)
{
    double full = MP_PI * d.r * d.r;
    if (d.r <= 0) return 0;
    if (n > MP_DISKS_MAX) return NAN;
    mp__disk rel[MP_DISKS_MAX + 1];
    arc scratch[4 * (MP_DISKS_MAX + 2)];
    size_t m = 0;
    for (size_t i = 0; i < n; i++) { /* the disks that overlap D0, centred on D0 */
        double dx = u[i].x - d.x, dy = u[i].y - d.y, dist = len2d(dx, dy);
        if (u[i].r <= 0 || dist >= d.r + u[i].r) continue;
        if (dist + d.r <= u[i].r) return 0;
        rel[m++] = (mp__disk){dx, dy, u[i].r};
    }
    if (m == 0) return full; /* nothing overlaps: the same value as the empty set */
    rel[m] = (mp__disk){0, 0, d.r};
    arc *cov = scratch, *tmp = scratch + (m + 1), *outa = scratch + 3 * (m + 1);
    size_t nc = 0;
    for (size_t i = 0; i < m; i++) {
        double dist = len2d(rel[i].x, rel[i].y);
        if (dist + rel[i].r <= d.r) continue; /* inside D0: does not cover circle 0 */
        cov[nc++] = (arc){atan2(rel[i].y, rel[i].x), cover_half(d.r, rel[i].r, dist)};
    }
    size_t nf = free_arcs(0, TWO_PI, cov, nc, tmp, outa);
    double sum = 0;
    for (size_t k = 0; k < nf; k++) sum += 0.5 * d.r * d.r * (outa[k].b - outa[k].a);
    for (size_t i = 0; i < m; i++) sum += inner_arcs(rel, m, i, cov, tmp, outa);
    return sum < 0 ? 0 : sum > full ? full : sum;
}

double mp__disk_union_area(const mp__disk *u, size_t n)
{
    double a = 0;
    for (size_t i = 0; i < n; i++) a += mp__disk_gain(u[i], u, i);
    return a;
}
