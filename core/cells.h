/*
 * cells.h - the robots' cells of a layer: robots per part, sites, cells.
 *
 * Given the robot count N, mp__cells_build splits it among the layer's
 * parts (polygons) in proportion to their areas (largest remainder), every
 * part of at least min_part_area of the layer getting one robot or more;
 * smaller parts are islands, printed by the robot whose site is nearest.
 * The robots of a part get sites on its boundary by the genetic algorithm
 * (place.h) over the part's faces (faces.h): a cell is grown from each
 * site, connected and inside its part.  With MP_BALANCE_EXACT, weights
 * then make the cells of each part equal in area (balance.h).
 */
#ifndef MP_CELLS_H
#define MP_CELLS_H

#include "bindex.h"

/* Faces for the GA: about this share of the smallest cell each, with
 * boundary samples (the sites it may pick) MP_CELLS_GA_FINE times closer
 * than the faces' size; at least MP_CELLS_MIN_SAMPLES_PER_ROBOT samples
 * per robot. */
#define MP_CELLS_GA_SHARE (1.0 / 32)
#define MP_CELLS_GA_FACES 6000.0 /* the grid has at most about this many faces */
#define MP_CELLS_GA_FINE 2.0
#define MP_CELLS_MIN_SAMPLES_PER_ROBOT 8

/* The exact balance: faces of this share of the smallest cell, Newton
 * steps at most, and the max/min - 1 it stops at. */
#define MP_CELLS_EXACT_SHARE (1.0 / 400)
#define MP_CELLS_EXACT_FACES 40000.0
#define MP_CELLS_EXACT_STEPS 30
#define MP_CELLS_EXACT_TOL 0.004

/* Called once per GA generation, over all parts (generation counts up to
 * generations). */
typedef void (*mp__cells_progress_fn)(void *user, int generation, int generations, double best);

/* Fills r->robots (and robots_from_selection), robots_by_part, sites,
 * cells (and their polygons), search and balance_iterations for a layer
 * that asks for `robots` robots.  Returns MP_OK, or an error code with
 * err filled (r is then partially filled; mp_result_free releases it). */
int mp__cells_build(const mp__layer *l, const mp__bindex *bi, int robots, const mp_params *p, const mp_ctx *ctx,
                    mp__cells_progress_fn cb, void *cb_user, mp_result *r, mp_error *err);

/* Releases the polygons and islands of a cell (not the cell itself). */
void mp__cell_clear(mp_cell *c);

#endif
