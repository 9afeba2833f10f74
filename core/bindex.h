/*
 * bindex.h - a uniform-grid index of the boundary edges of a layer.
 *
 * Answers the three queries the MAT and the cells need, in time that does
 * not grow with the vertex count of typical layers: distance to the
 * boundary, point in layer, and whether a segment touches the boundary.
 */
#ifndef MP_BINDEX_H
#define MP_BINDEX_H

#include "validate.h"

typedef struct mp__bindex mp__bindex;

/* Builds the index of l's edges (l is borrowed and must outlive the index).
 * Returns MP_OK or MP_ENOMEM. */
int mp__bindex_build(const mp__layer *l, mp__bindex **out);
void mp__bindex_free(mp__bindex *b);

/* Exact Euclidean distance from p to the nearest boundary edge, mm. */
double mp__bindex_dist(const mp__bindex *b, mp_pt p);

/* 1 if p is inside the layer (even-odd rule over all rings); points on the
 * boundary may go either way. */
int mp__bindex_inside(const mp__bindex *b, mp_pt p);

/* 1 if segment pq touches or crosses any boundary edge. */
int mp__bindex_hits(const mp__bindex *b, mp_pt p, mp_pt q);

#endif
