/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * check.h - the invariants a result must meet before it leaves the core.
 *
 * mp__check_result() tests, cheaply and independently of how the cells
 * were built: the robot count is the one asked for (params.robots, else
 * the selection's); robots by region add up to it and cells are listed region
 * by region; every cell is one non-empty polygon in its region; every site
 * lies on its cell unless the cell says site_inside = 0; every island is
 * a region without robots, printed once; cell areas plus islands add up to
 * the cell's work and to the layer's area.  Tolerances scale with the
 * layer: MP_CHECK_LENGTH of its bounding box's diagonal for distances,
 * MP_CHECK_AREA of its area plus its perimeter times MP_CHECK_LENGTH of
 * the diagonal for areas.  A violation is MP_EINTERNAL ("internal"), the
 * message naming the cell and the figures.
 */
#ifndef MP_CHECK_H
#define MP_CHECK_H

#include "validate.h"

#define MP_CHECK_LENGTH 1e-6
#define MP_CHECK_AREA 1e-6

/* MP_OK, or MP_EINTERNAL with err naming the broken invariant. */
int mp__check_result(const mp__layer *l, const mp_params *p, const mp_result *r, mp_error *err);

#endif
