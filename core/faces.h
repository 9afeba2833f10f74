/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * faces.h - the layer cut into small faces, and the GA's cells made of
 * them.
 *
 * The faces are the Voronoi cells, within the layer, of the boundary
 * samples and of the points of a jittered triangular grid inside the layer
 * (step h, at least h / 2 from the boundary): pieces of about h^2 mm^2.
 * Two faces are neighbours when they share a piece of Voronoi ridge inside
 * the layer.  The faces tile the layer exactly (their areas, by Green's
 * theorem over the same pieces, add up to the layer's), each is connected
 * (a piece cut off from its point is given to the face beside it) and lies
 * in one region of the layer.
 *
 * They are the genetic algorithm's fast measure (the cells returned are
 * exact: power.h).  The GA's cell of a robot is its power-diagram cell
 * made of faces, kept connected:
 * a face goes to the site nearest its centroid in power distance
 * |x - p|^2 - w (w = 0 unless balancing exactly: plain Voronoi), each cell
 * keeps the largest connected piece of its faces, and a piece cut off from
 * it (by a concavity, a hole) goes to the neighbouring cell whose site is
 * nearest.  So a cell is one connected region inside one region: it cannot
 * leak across a concavity or into another region.
 */
#ifndef MP_FACES_H
#define MP_FACES_H

#include "bindex.h"
#include "sample.h"

typedef struct mp__faces mp__faces;

/* Up to this many sites, every face is compared with every site; above,
 * the sites are put in buckets first (same answer, less work). */
/* A cell keeps the piece of its faces that holds its site unless another
 * piece is over 1 / MP_FACES_SITE_PIECE times larger (then that one). */
#define MP_FACES_SITE_PIECE 0.5

/* A face with no area (a fault of the construction on a degenerate
 * configuration of points) makes the faces be built again with the grid
 * jittered otherwise, up to this many times in all. */
#define MP_FACES_TRIES 4

#ifndef MP_FACES_SCAN
#define MP_FACES_SCAN 256
#endif

/* Builds the faces of layer l from its samples s and a grid of step
 * sqrt(grid_area) (0 = no grid) (all borrowed; they must outlive the
 * faces): face i < s->n is sample i's, faces beyond are the grid points'.
 * Returns MP_OK, MP_ENOMEM or MP_EGEOM with err filled. */
int mp__faces_build(const mp__layer *l, const mp__bindex *bi, const mp__samples *s, double grid_area,
                    mp__faces **out, mp_error *err);
void mp__faces_free(mp__faces *f);

/* Number of faces (of region p), and the area (mm^2) of face i. */
size_t mp__faces_count(const mp__faces *f);
size_t mp__faces_in_region(const mp__faces *f, size_t p);
double mp__faces_area(const mp__faces *f, size_t i);

/* The cells of the n >= 1 sites (face indices site[k], distinct, all
 * boundary samples of region `region`) with weights w (mm^2; NULL = all 0).
 * owner[i] (mp__faces_count entries) gets the cell of face i, -1 for the
 * faces of other regions; areas[k] the area of cell k.  Uses scratch inside
 * f: one call at a time per faces object. */
void mp__faces_grow(mp__faces *f, size_t region, const size_t *site, const double *w, size_t n, int *owner,
                    double *areas);

/* Length (mm) of the border between cells k and j of an assignment, for
 * every pair, as a dense n x n matrix len[k * n + j]. */
void mp__faces_borders(const mp__faces *f, const int *owner, size_t n, double *len);

#endif
