/*
 * robot.h - what a cell costs the robot that prints it (core robot; the
 * model, mp_robot, is in medialpart.h).
 *
 * The toolpath of a polygon (a cell's, or an island's) is measured as a
 * slicer lays it: `walls` perimeters, the k-th the polygon offset inwards
 * by (k + 1/2) line widths (Clipper, mitred corners), then infill lines
 * across what is left inside the last wall (the polygon offset by walls x
 * line), horizontal, line / infill mm apart, the first half a spacing
 * above the bottom.  Above MP_ROBOT_ROWS rows, MP_ROBOT_ROWS rows evenly
 * spread stand for all of them (their lengths scaled).  Travel is the
 * straight move from the end of one printed piece to the start of the
 * next: the walls in order, then the infill rows bottom to top,
 * alternately left to right and right to left.  Time = toolpath / speed +
 * travel / travel speed.  Reach is the farthest vertex of the cell and its
 * islands from where the robot stands (a polygon's farthest point from a
 * point is one of its vertices, so this is exact).
 */
#ifndef MP_ROBOT_H
#define MP_ROBOT_H

#include "medialpart.h"

#define MP_ROBOT_ROWS 4096
/* Rounds of robots added for reach (mp_partition) before unreachable. */
#define MP_REACH_ROUNDS 8
/* The grid the offsets are computed on: this share of a line width. */
#define MP_ROBOT_GRID (1.0 / 4096)

/* Fills c's reach_mm (from c->from), toolpath_mm, travel_mm and time_s
 * from its polygons and islands.  MP_OK, MP_ENOMEM or MP_EGEOM. */
int mp__robot_cell(const mp_robot *rb, mp_cell *c, mp_error *err);

#endif
