/*
 * cells.h - areas and polygons of the robots' cells.
 *
 * A cell is the Voronoi cell of a robot site (a point on the boundary)
 * intersected with the layer.  Two ways to get them:
 *  - mp__cellarea_eval(): areas only, for the GA's fitness loop.  No
 *    polygon is built: the area of each cell comes from Green's theorem
 *    over the boundary pieces nearest to its site plus the Voronoi edges
 *    inside the layer (whose ends are the points where the nearest site
 *    changes along the boundary).  O(n + N^2) per call for n boundary
 *    vertices and N sites; a Sutherland-Hodgman area clip (exact for a
 *    convex window) is the fallback when the fast path's areas do not add
 *    up to the layer area.
 *  - mp__cells_exact(): the final cells as exact polygons (CGAL, geom.h).
 */
#ifndef MP_CELLS_H
#define MP_CELLS_H

#include "bindex.h"

typedef struct mp__cellarea mp__cellarea;

/* An evaluator for up to nmax sites on layer l (borrowed, with its index).
 * Returns MP_OK or MP_ENOMEM. */
int mp__cellarea_create(const mp__layer *l, const mp__bindex *bi, size_t nmax, mp__cellarea **out);
void mp__cellarea_free(mp__cellarea *c);

/* Areas (mm^2) of the n <= nmax cells of the distinct sites.  Returns the
 * number of fallbacks taken (0 or 1), for statistics. */
int mp__cellarea_eval(mp__cellarea *c, const mp_pt *sites, size_t n, double *areas);

/* The same areas by Sutherland-Hodgman clipping of every ring against
 * every cell: slower, used as the fallback and as the tests' reference. */
void mp__cellarea_clip(mp__cellarea *c, const mp_pt *sites, size_t n, double *areas);

/* Final cells: cells[n] filled with polygons and exact areas (the caller
 * frees each with mp__cell_clear).  Returns MP_OK, MP_EGEOM or MP_ENOMEM. */
int mp__cells_exact(const mp__layer *l, const mp_pt *sites, size_t n, mp_cell *cells, mp_error *err);
void mp__cell_clear(mp_cell *c);

#endif
