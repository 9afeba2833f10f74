/*
 * mat.h - the approximate medial axis transform of a layer as a graph.
 *
 * The Voronoi diagram of the boundary samples (geom.h) gives candidate
 * ridges; a ridge is kept when both its ends are inside the layer, it does
 * not touch the boundary, and its two generating samples subtend at least
 * prune_angle at one of its ends (smaller angles come from neighbouring
 * samples around a shallow polygon vertex: boundary noise, not skeleton).
 * Voronoi vertices closer than MP_MAT_MERGE_TOL * spacing are merged, so
 * co-circular samples give one vertex of the true degree.  r(v) is the
 * exact distance from v to the boundary polygon.
 */
#ifndef MP_MAT_H
#define MP_MAT_H

#include "bindex.h"
#include "sample.h"

#define MP_MAT_MERGE_TOL 1e-6

typedef struct mp__mat {
    mp_mat_vertex *v; /* nv vertices, degree >= 1 */
    size_t nv;
    size_t (*e)[2];   /* ne edges, e[i][0] < e[i][1], sorted, no duplicates */
    size_t ne;
    size_t *adj_off;  /* neighbours of v: adj[adj_off[v] .. adj_off[v+1]) */
    size_t *adj;
    size_t branch_points; /* vertices of degree >= 3 */
} mp__mat;

/* Builds the MAT graph.  Returns MP_OK and an owned graph (free with
 * mp__mat_free), or MP_EGEOM / MP_ENOMEM / MP_ECANCELED / MP_EDEADLINE
 * with err filled. */
int mp__mat_build(const mp__layer *l, const mp__bindex *bi, const mp__samples *s,
                  double prune_angle_deg, const mp_ctx *ctx, mp__mat **out, mp_error *err);
void mp__mat_free(mp__mat *m);

#endif
