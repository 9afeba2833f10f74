/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * power.h - the exact cells of one region of a layer: the power diagram of
 * its robots' sites, clipped to the region, kept connected.
 *
 * Site k with weight w_k owns the points x of the region where
 * |x - p_k|^2 - w_k is least: a convex polygon cut by straight borders
 * (half-planes), intersected with the region by Clipper (geom.h) on an
 * integer grid of quantum q, a power of two about 1 / MP_POWER_GRID of
 * the region's size (Clipper's full 62-bit range): every border between two cells is a straight segment, and two
 * cells meet along the very same grid points.  A power cell that the
 * region's concavities or holes cut in pieces keeps one piece, the one
 * holding its site (the nearest to it when a weight moved the border past
 * the site: site_inside is then 0); every other piece goes to the
 * neighbouring cell it shares the longest border with, so each cell is one
 * connected polygon.  Only those moved pieces bend a seam, and they make
 * the areas jump as the weights move, so the balance may stop short of its
 * tolerance where they are large (acute notches, many robots).
 */
#ifndef MP_POWER_H
#define MP_POWER_H

#include "medialpart.h"
#include "validate.h"

#define MP_POWER_GRID 1099511627776.0 /* 2^40 */
/* Two points, edges or lines closer than this share of the region's size
 * are the same (the rounding of corners computed in doubles). */
#define MP_POWER_TOL 1e-9

typedef struct mp__power mp__power;

/* Prepares polygon `region` of l (borrowed; it must outlive the object).
 * Returns MP_OK, MP_ENOMEM or MP_EGEOM with err filled. */
int mp__power_new(const mp__layer *l, size_t region, mp__power **out, mp_error *err);
void mp__power_free(mp__power *pw);

/* The cells of the n >= 1 sites pt (distinct, in the region) with weights w
 * (mm^2; NULL = all 0): areas[k] (mm^2) of the connected cells (of the
 * plain power cells, pieces and all, unless connect); when J is
 * not NULL, J[k * n + j] = dA_k / dw_j, the derivative of the connected
 * cells' areas (moved pieces included) by the weights.  The cells stay in
 * pw until the next call.  Returns MP_OK, MP_ENOMEM or MP_EGEOM with err
 * filled. */
int mp__power_cells(mp__power *pw, const mp_pt *pt, const double *w, size_t n, int connect, double *areas,
                    double *J, mp_error *err);

/* Copies cell k of the last mp__power_cells into c: polys, npolys,
 * connected (npolys == 1), site_inside and area.  MP_OK or MP_ENOMEM. */
int mp__power_cell(const mp__power *pw, size_t k, mp_cell *c);

/* Pieces that moved to a neighbour in the last call. */
size_t mp__power_moved(const mp__power *pw);

#endif
