/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * schedule.h - a layer's schedule (core schedule): each robot's cell cut
 * into tasks - its safe zone, farther than robot.clearance from every
 * other robot's cell, and its border zones, within the clearance of a
 * neighbour's cell (each border point with the first neighbour it is near,
 * so the zones do not overlap) - and a start time for each, such that a
 * robot does one task at a time and two tasks of different robots that
 * are closer than the clearance (measured between their geometries: the
 * one grown by the clearance meets the other) never run at the same
 * moment.  Safe zones conflict with nothing and start at once; the border
 * tasks are list-scheduled: the robot free first takes the task of its
 * own that can start soonest (safe first, then its border zones), each at
 * the first gap in its conflicting tasks' times.  The lower bound is the
 * busiest robot's own work; the schedule is optimal when it meets it.  A
 * task's time is its zone's share of the cell's print time by area.
 * Layers of up to MP_SCHEDULE_EXACT robots are then solved exactly
 * (milp.h, GLPK), from the list schedule: method "milp", optimal when
 * proven.  With
 * no clearance every cell is one task at time 0.
 *
 * Geometry on a grid of MP_SCHEDULE_GRID mm (Clipper); the clearance's
 * buffer has mitred corners, so conflicts are, if anything, overcounted.
 */
#ifndef MP_SCHEDULE_H
#define MP_SCHEDULE_H

#include "medialpart.h"

#define MP_SCHEDULE_GRID (1.0 / 1024)
/* Border zones are cut into squares of this many clearances (a grid
 * aligned with the layer's origin), so that the far ends of a seam can
 * print at the same moment. */
#ifndef MP_SCHEDULE_TILE
#define MP_SCHEDULE_TILE 0.25
#endif
/* Layers solved exactly (milp.h) after the list schedule: this many
 * robots and tasks at most. */
#define MP_SCHEDULE_EXACT 8
#define MP_SCHEDULE_EXACT_TASKS 16 /* (48 made small parts' plans 40x slower for no shorter schedule) */
#define MP_SCHEDULE_CLOSE 1.01 /* ... when the list schedule is more than 1 % over its bound */

/* Fills r->schedule from its cells (and sets r->time_s to its makespan),
 * checking ctx's cancel and deadline (may be NULL) as it goes.  MP_OK,
 * MP_ENOMEM, MP_EGEOM, MP_ECANCELED or MP_EDEADLINE (r->schedule empty
 * then). */
int mp__schedule_build(mp_result *r, const mp_robot *rb, const mp_ctx *ctx, mp_error *err);
/* Frees s's tasks. */
void mp__schedule_clear(mp_schedule *s);

#endif
