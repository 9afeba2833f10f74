/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * mat.h - the approximate medial axis transform of a layer as a graph.
 *
 * The Voronoi diagram of the boundary samples (geom.h) gives candidate
 * ridges; a ridge is kept when both its ends are inside the layer, it does
 * not touch the boundary, and its two generating samples subtend at least
 * prune_angle at one of its ends (smaller angles come from neighbouring
 * samples around a shallow polygon vertex: boundary noise, not skeleton).
 * A vertex on no kept ridge is kept when its own samples spread over
 * prune_angle (a circle's centre).  Voronoi vertices closer than
 * MP_MAT_MERGE_TOL * spacing are merged.  r(v) is the exact distance from
 * v to the boundary polygon.
 *
 * A vertex's degree is not its number of graph edges but the number of
 * pieces of boundary its disk touches (mp__mat_degree).  A vertex whose
 * generating samples lie on three or more pieces is a sampled junction:
 * mp__mat_build moves it onto the polygon's exact junction (the point
 * equidistant from those pieces) when there is one nearby, so junctions
 * and their degrees do not depend on the sampling.
 */
#ifndef MP_MAT_H
#define MP_MAT_H

#include "bindex.h"
#include "sample.h"

#define MP_MAT_MERGE_TOL 1e-6

/* Two touched points are one piece of boundary when the boundary between
 * them stays within (1 + MP_MAT_CONTACT_TOL) r of the centre: a polygon
 * corner that turns by less than 2 acos(1 / (1 + tol)) = 16 degrees does
 * not split what a disk touches on either side of it. */
#define MP_MAT_CONTACT_TOL 0.01

/* A piece is touched by the exact maximal disk when it comes within
 * (1 + MP_MAT_TOUCH_TOL) r of the centre (rounding only). */
#define MP_MAT_TOUCH_TOL 1e-6

/* Pieces examined around one vertex, at most. */
#define MP_MAT_MAX_PIECES 64

typedef struct mp__mat {
    mp_mat_vertex *v; /* nv vertices; degree is 0 until mp__mat_degree */
    double *rho;      /* distance from each vertex to its generating samples
                         (>= r: the Voronoi circle through them), mm */
    size_t nv;
    size_t (*e)[2];   /* ne edges, e[i][0] < e[i][1], sorted, no duplicates */
    size_t ne;
    size_t *adj_off;  /* neighbours of v: adj[adj_off[v] .. adj_off[v+1]) */
    size_t *adj;
    size_t branch_points; /* vertices with three or more graph edges */
    const mp__bindex *bi; /* borrowed */
    const mp__samples *s; /* borrowed */
    size_t *gen_off;      /* generating samples of v: gen[gen_off[v] .. gen_off[v+1]) */
    size_t *gen;
    size_t *scratch_at;
    size_t *scratch;      /* for mp__bindex_pieces */
    mp__piece *pieces;    /* MP_MAT_MAX_PIECES, scratch */
} mp__mat;

/* Builds the MAT graph.  Returns MP_OK and an owned graph (free with
 * mp__mat_free; it borrows bi), or MP_EGEOM / MP_ENOMEM / MP_ECANCELED /
 * MP_EDEADLINE with err filled. */
int mp__mat_build(const mp__layer *l, const mp__bindex *bi, const mp__samples *s,
                  double prune_angle_deg, const mp_ctx *ctx, mp__mat **out, mp_error *err);
void mp__mat_free(mp__mat *m);

/* The degree of vertex v (paper section 3.2): the number of separate
 * pieces of boundary its maximal disk touches, i.e. of the contact set
 * {p on the boundary : |p - v| <= rho(v) + contact_tol * r(v)}.  rho
 * absorbs the sampling (the disk through the generating samples), the
 * relative tolerance the boundary's own facets: a polygon whose vertices
 * turn by less than prune_angle is touched as one smooth piece.  At least
 * 1; computed on first use and cached. */
int mp__mat_degree(mp__mat *m, size_t v);

#endif
