/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * cells.h - the robots' cells of a layer: robots per region, sites, cells.
 *
 * Given the robot count N (the geometry's, or the user's: it is always
 * kept), mp__cells_build chooses how many robots each region (polygon) gets
 * so that the largest robot's work is least: the regions, largest first, of
 * which the first m get robots (each next robot to the region whose robots
 * carry most), the others riding as islands with the least loaded robot,
 * m chosen for the smallest makespan.  Regions under min_region_area of the
 * layer always ride.  The robots of a region get sites on its boundary by
 * the genetic algorithm (place.h) over the region's faces (faces.h).  The
 * cells returned are exact: the power diagram of the sites clipped to the
 * region (power.h); with MP_BALANCE_EXACT, weights make the cells of each
 * region equal in area (balance.h: Newton on the faces for a first guess,
 * then on the exact cells).  An island goes, largest first, to the
 * nearest robot that can take it without raising the planned makespan.
 */
#ifndef MP_CELLS_H
#define MP_CELLS_H

#include "bindex.h"

/* Faces for the GA: about this share of the smallest cell each, with
 * boundary samples (the sites it may pick) MP_CELLS_GA_FINE times closer
 * than the faces' size; at least MP_CELLS_MIN_SAMPLES_PER_ROBOT samples
 * per robot. */
#define MP_CELLS_GA_SHARE (1.0 / 16)
#define MP_CELLS_GA_FACES 3000.0 /* the grid has at most about this many faces */
#define MP_CELLS_GA_FINE 2.0
#define MP_CELLS_MIN_SAMPLES_PER_ROBOT 8

/* The exact balance: Newton steps at most and the max/min - 1 they stop
 * at, on the GA's faces (the first guess) and then on the exact cells. */
#define MP_CELLS_FACE_STEPS 12
#define MP_CELLS_FACE_TOL 0.02
#define MP_CELLS_EXACT_STEPS 30
#define MP_CELLS_EXACT_TOL 0.004
#define MP_CELLS_ROUNDS 10 /* of targets moved by what the connected cells lack, */
#define MP_CELLS_ROUND_STEP 0.5 /* times that */
#define MP_CELLS_NUDGES 12 /* balances with a site slid, where it stops short */

/* Robots that stay put: with a warm start (the layer below) whose sites
 * give every region with two robots or more some of its robots (the others
 * go, one at a time, to the middle of the longest run of boundary samples
 * between two sites), the cells are balanced from those sites (no GA)
 * and kept when the largest max/min
 * within a region is at most 1 + MP_CELLS_WARM_TOL (search.placement
 * "warm"); else the GA places them as without a warm start. */
#define MP_CELLS_WARM_TOL 0.01

/* MP_BALANCE_TIME: rounds of targets scaled by the print times, and the
 * max/min - 1 of a region's times they stop at. */
#define MP_CELLS_TIME_ROUNDS 4
#define MP_CELLS_STAGGER_MAX 0.05 /* seam_shift moves a robot's area by this share of it at most */
#define MP_CELLS_TIME_TOL 0.01

/* A robot that prints islands keeps a cell of at least this share of its
 * region's area per robot. */
#define MP_CELLS_MIN_CELL 0.25

/* Called once per GA generation, over all regions (generation counts up to
 * generations). */
typedef void (*mp__cells_progress_fn)(void *user, int generation, int generations, double best);

/* MP_BALANCE_TIME's clock: t[k], the time robot k of r's cells (their
 * print times measured) ends, when that is more than its print time (the
 * layer's schedule, with its waits).  MP_OK or an error code. */
typedef int (*mp__cells_time_fn)(void *user, mp_result *r, double *t, mp_error *err);

/* Fills r->robots (and robots_from_selection), robots_by_region, sites,
 * cells (and their polygons), search and balance_iterations for a layer
 * that asks for `robots` robots.  Returns MP_OK, or an error code with
 * err filled (r is then partially filled; mp_result_free releases it). */
int mp__cells_build(const mp__layer *l, const mp__bindex *bi, int robots, const mp_params *p, const mp_ctx *ctx,
                    mp__cells_progress_fn cb, mp__cells_time_fn clock, void *cb_user, mp_result *r, mp_error *err);

/* The index in r->cells of robot id `robot`'s cell (0 when it has none). */
size_t mp__cell_of(const mp_result *r, size_t robot);

/* Releases the polygons and islands of a cell (not the cell itself). */
void mp__cell_clear(mp_cell *c);

#endif
