/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * bindex.h - a uniform-grid index of the boundary edges of a layer.
 *
 * Answers the queries the MAT and the cells need, in time that does not
 * grow with the vertex count of typical layers: distance to the boundary,
 * point in layer, whether a segment touches the boundary, and the pieces
 * of the boundary a disk touches.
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

/* A piece of the boundary near a point: consecutive edges of one ring. */
typedef struct mp__piece {
    size_t ring;
    size_t e0, n;  /* its edges: e0, e0 + 1, ... (cyclic within the ring), n of
                      them (an edge is named by the index of its first point) */
    mp_pt near;    /* its nearest point to the centre asked about */
    double d;      /* the distance to it, mm */
    int held;      /* it holds one of the edges asked about */
} mp__piece;

/* The contact set of the disk (c, R), the boundary points within R of c,
 * as connected pieces (a ring entirely within R is one piece).  Writes up
 * to cap of them to out (with near, d and held: whether the piece holds
 * one of the edges at[0..nat)) and returns how many there are.  scratch
 * must hold mp__bindex_entries(b) elements. */
size_t mp__bindex_pieces(const mp__bindex *b, mp_pt c, double R, const size_t *at, size_t nat, mp__piece *out,
                         size_t cap, size_t *scratch);

/* Distance from c to piece pc (its nearest point to *near), mm. */
double mp__bindex_piece_near(const mp__bindex *b, const mp__piece *pc, mp_pt c, mp_pt *near);

/* Calls fn for every boundary edge (index of its first point, its end
 * points) listed in a grid cell that segment pq passes through; an edge
 * may come more than once. */
void mp__bindex_along(const mp__bindex *b, mp_pt p, mp_pt q, void (*fn)(void *user, size_t edge, mp_pt a, mp_pt c),
                      void *user);

/* The ring of an edge, and the index of the edge's second point. */
size_t mp__bindex_ring_of(const mp__bindex *b, size_t edge);
size_t mp__bindex_next(const mp__bindex *b, size_t edge);

/* Size of the grid's edge lists (an upper bound of any query's edges). */
size_t mp__bindex_entries(const mp__bindex *b);

#endif
