/*
 * geom.h - the narrow C boundary in front of CGAL.
 *
 * Everything CGAL does for medialpart goes through these functions: the
 * Delaunay/Voronoi diagram of the boundary samples (geom_voronoi.cpp) and
 * the exact final cells, i.e. Voronoi cells of the robot sites intersected
 * with the layer (geom_cells.cpp).  Only plain C types cross: no CGAL or
 * std:: type, no exception.  Every function returns 0 on success or a
 * negative MP_GEOM_* code, with a message copied into the caller's buffer.
 * Arrays handed out are malloc'ed; the caller frees them (mp_geom_shape_free
 * for shapes, free() for the rest).
 */
#ifndef MP_GEOM_H
#define MP_GEOM_H

#include <stddef.h>

#ifdef __cplusplus
#define MP_GEOM_NOEXCEPT noexcept
extern "C" {
#else
#define MP_GEOM_NOEXCEPT
#endif

enum {
    MP_GEOM_OK = 0,
    MP_GEOM_ENOMEM = -1,   /* std::bad_alloc */
    MP_GEOM_EFAIL = -2,    /* a CGAL precondition or construction failed */
    MP_GEOM_EINTERNAL = -3 /* anything else */
};

/* One finite Voronoi ridge: it joins Voronoi vertices v[0] and v[1] and is
 * the dual of the Delaunay edge between samples s[0] and s[1]. */
typedef struct mp_geom_ridge {
    size_t v[2];
    size_t s[2];
} mp_geom_ridge;

/* Voronoi diagram of n >= 3 points xy[2n] (not all collinear, distinct).
 * On success *vxy holds 2 * *nv doubles (circumcentres of the finite
 * Delaunay faces, in a canonical order that depends only on the input),
 * *vsamples the 3 * *nv indices of the points each circle passes through
 * (ascending per vertex), and *ridges holds *nr ridges between two finite
 * faces.  Points are inserted in CGAL's spatial order (a Hilbert sort
 * after a shuffle by a generator with a fixed seed, local to the call), so
 * the result depends on the input only. */
int mp_geom_voronoi(const double *xy, size_t n, double **vxy, size_t **vsamples, size_t *nv,
                    mp_geom_ridge **ridges, size_t *nr, char *msg,
                    size_t msglen) MP_GEOM_NOEXCEPT;

/* Delaunay edges of n >= 2 distinct points xy[2n]: writes at most cap
 * pairs (i, j), i < j, to pairs[2 * cap] and their count to *ne.  Used to
 * find the Voronoi neighbours of many robot sites quickly; no allocation
 * escapes. */
int mp_geom_delaunay_edges(const double *xy, size_t n, size_t *pairs, size_t cap, size_t *ne, char *msg,
                           size_t msglen) MP_GEOM_NOEXCEPT;

/* A set of polygons with holes, flattened: polygon p has poly_nrings[p]
 * rings (the first is the outer ring, counter-clockwise; the others are
 * holes, clockwise), ring k has ring_len[k] points (not closed), and the
 * points of all rings follow one another in xy (2 doubles each). */
typedef struct mp_geom_shape {
    double *xy;
    size_t npts;
    size_t *ring_len;
    size_t nrings;
    size_t *poly_nrings;
    size_t npolys;
    double area; /* mm^2, computed exactly then rounded (output only) */
} mp_geom_shape;

/* Releases the arrays of a shape filled by this module; NULL is a no-op. */
void mp_geom_shape_free(mp_geom_shape *s) MP_GEOM_NOEXCEPT;

/* Exact cells: for each of the n sites (xy[2n], distinct), the Voronoi cell
 * of the site among all sites, intersected with the layer (a valid shape as
 * above).  cells[n] must be zeroed by the caller; on success each holds the
 * cell as a shape (possibly several polygons) with its exact area.  On
 * failure the cells filled so far are released. */
int mp_geom_cells(const mp_geom_shape *layer, const double *sites, size_t n,
                  mp_geom_shape *cells, char *msg, size_t msglen) MP_GEOM_NOEXCEPT;

#ifdef __cplusplus
}
#endif
#endif
