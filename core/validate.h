/*
 * validate.h - input validation and normalisation of a layer.
 *
 * mp__layer_build() checks a borrowed mp_layer_in before any geometry work
 * (finite and bounded coordinates, >= 3 distinct vertices per ring, no
 * self-intersection, no two rings crossing or touching, holes inside their
 * outer ring and not inside each other, parts of a MultiPolygon disjoint,
 * positive area, size limits) and returns an owned, normalised copy: closing
 * and repeated points removed, outer rings counter-clockwise, holes
 * clockwise (so the interior is always on the left of every edge).
 */
#ifndef MP_VALIDATE_H
#define MP_VALIDATE_H

#include "medialpart.h"

typedef struct mp__layer {
    mp_pt *pts;        /* all rings, one after another, not closed */
    size_t npts;
    size_t *ring_off;  /* ring k is pts[ring_off[k] .. ring_off[k+1]) */
    size_t nrings;     /* rings in file order: polygon 0 outer, its holes, ... */
    size_t *ring_poly; /* polygon of each ring */
    int *ring_hole;    /* 1 for holes */
    size_t npolys;
    double area;       /* mm^2, > 0 */
    double bbox[4];    /* xmin, ymin, xmax, ymax */
    double z;
    int has_z;
} mp__layer;

/* Validates and normalises in.  Returns MP_OK and an owned layer in *out
 * (free with mp__layer_free), or an error code with err naming the ring,
 * vertex and coordinates. */
int mp__layer_build(const mp_layer_in *in, mp__layer **out, mp_error *err);
void mp__layer_free(mp__layer *l);

/* 1 if p is strictly inside ring k of l (even-odd test on that ring). */
int mp__ring_contains(const mp__layer *l, size_t k, mp_pt p);

/* Twice the signed area of triangle abc: > 0 when it turns left. */
static inline double mp__orient(mp_pt a, mp_pt b, mp_pt c)
{
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

/* Signed area of ring k (positive when counter-clockwise), mm^2. */
double mp__ring_area(const mp__layer *l, size_t k);

#endif
