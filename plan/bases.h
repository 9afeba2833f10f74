/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * bases.h - where a part's robots stand (plan, internal to plan/): the
 * footprint's convex hull (every layer's points: a superset of their
 * union), pushed out by the standoff, and the team's bases evenly spaced
 * along that curve (straight edges pushed out, arcs of the standoff's
 * radius around the corners), from the hull's lowest-then-leftmost
 * corner.  The most that fit are the most so placed that stay
 * base_spacing apart, pairwise.
 *
 * Ownership: a footprint owns its hull; mp__footprint_free releases it.
 */
#ifndef MP_PLAN_BASES_H
#define MP_PLAN_BASES_H

#include <stddef.h>

#include "medialpart.h"

#define MP_PLAN_PI 3.14159265358979323846

typedef struct mp__footprint {
    mp_pt *hull;      /* counter-clockwise, no point repeated */
    size_t n;
    double standoff;  /* mm */
    double length;    /* of the curve the bases stand on, mm */
} mp__footprint;

/* The footprint of layers in[0 .. n) (NULL ones skipped), the bases
 * standoff mm outside it.  0, or -1 when memory runs out; no point at all
 * leaves f->n 0. */
int mp__footprint_build(const mp_layer_in *const *in, size_t n, double standoff, mp__footprint *f);
void mp__footprint_free(mp__footprint *f);
/* t bases evenly spaced along the curve, into bases[0 .. t). */
void mp__footprint_place(const mp__footprint *f, int t, mp_pt *bases);
/* The most bases, at most `most`, that stand spacing apart (0 when the
 * footprint is empty). */
int mp__footprint_fits(const mp__footprint *f, double spacing, int most);

#endif
