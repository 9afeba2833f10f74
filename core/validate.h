/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * validate.h - input validation and normalisation of a layer.
 *
 * mp__layer_build() checks a borrowed mp_layer_in before any geometry work
 * (finite and bounded coordinates, >= 3 distinct vertices per ring, no
 * self-intersection, no two rings crossing or touching, holes inside their
 * outer ring and not inside each other, regions of a MultiPolygon disjoint,
 * positive area, size limits) and returns an owned, normalised copy: closing
 * and repeated points removed, outer rings counter-clockwise, holes
 * clockwise (so the interior is always on the left of every edge), every
 * ring starting at its lowest vertex (least x, then least y), so that the
 * same shape listed from another vertex or in the other direction gives
 * the same normalised layer.
 */
#ifndef MP_VALIDATE_H
#define MP_VALIDATE_H

#include <math.h>
#include <stdlib.h>

#include "medialpart.h"

typedef struct mp__layer {
    mp_pt *pts;        /* all rings, one after another, not closed */
    size_t npts;
    size_t *ring_off;  /* ring k is pts[ring_off[k] .. ring_off[k+1]) */
    size_t nrings;     /* rings in file order: polygon 0 outer, its holes, ... */
    size_t *ring_poly; /* polygon of each ring */
    int *ring_hole;    /* 1 for holes */
    double *ring_s0;   /* arc length from ring k's first point here to the
                          file's vertex 0 of that ring, mm (rings start at
                          their lowest vertex: least x, then least y) */
    size_t npolys;
    double area;       /* mm^2, > 0 */
    mp_pt centroid;    /* area centroid, mm */
    double bbox[4];    /* xmin, ymin, xmax, ymax */
    double z;
    int has_z;
} mp__layer;

/* Validates and normalises in.  Returns MP_OK and an owned layer in *out
 * (free with mp__layer_free), or an error code with err naming the ring,
 * vertex and coordinates. */
int mp__layer_build(const mp_layer_in *in, mp__layer **out, mp_error *err);
void mp__layer_free(mp__layer *l);

/* The convex hull of l's outer rings as a layer of its own (owned, free with
 * mp__layer_free).  Returns MP_OK, or an error code with err filled. */
int mp__layer_hull(const mp__layer *l, mp__layer **out, mp_error *err);

/* 1 if p is strictly inside ring k of l (even-odd test on that ring). */
int mp__ring_contains(const mp__layer *l, size_t k, mp_pt p);
/* The same test against any ring r[0..n). */
int mp__pt_in_ring(const mp_pt *r, size_t n, mp_pt p);

/* Twice the signed area of triangle abc: > 0 when it turns left. */
static inline double mp__orient(mp_pt a, mp_pt b, mp_pt c)
{
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

/* Length of (x, y): sqrt without hypot's care for overflow, which
 * coordinates within MP_MAX_COORD never need (and hypot is slow). */
static inline double mp__len(double x, double y)
{
    return sqrt(x * x + y * y);
}

/* qsort, but for fewer than two elements too (where the array may be
 * NULL, which qsort does not allow). */
static inline void mp__sort(void *p, size_t n, size_t size, int (*cmp)(const void *, const void *))
{
    if (n > 1) qsort(p, n, size, cmp);
}

/* The point of segment ab nearest to p. */
static inline mp_pt mp__nearest_on_seg(mp_pt p, mp_pt a, mp_pt b)
{
    double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
    double t = l2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / l2 : 0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return (mp_pt){a.x + t * dx, a.y + t * dy};
}

/* Signed area of ring k (positive when counter-clockwise), mm^2. */
double mp__ring_area(const mp__layer *l, size_t k);

/* Length of all of l's rings, mm. */
double mp__layer_perimeter(const mp__layer *l);

#endif
