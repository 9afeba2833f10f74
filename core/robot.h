/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * robot.h - what a cell costs the robot that prints it (core robot; the
 * model, mp_robot, is in medialpart.h).
 *
 * The toolpath of a cell is toolpath.h's, laid whole (rows along x):
 * beads a spacing s = line - height (1 - pi/4) apart (a rounded bead's:
 * PrusaSlicer's Flow); `walls` perimeters, the k-th the polygon offset
 * inwards by line / 2 + k s (Clipper, mitred corners), then infill rows
 * across what is left inside the last wall (half a spacing more), s /
 * infill mm apart on the layer's grid, linked into zig-zags, travel only
 * between pieces.  Time = toolpath / speed + travel / travel speed + what
 * acceleration adds: each travel, and each printed run between corners,
 * is a move from and to MP_ROBOT_JERK at robot.accel.  Reach is the farthest vertex of the cell and its
 * islands from where the robot stands (a polygon's farthest point from a
 * point is one of its vertices, so this is exact).
 */
#ifndef MP_ROBOT_H
#define MP_ROBOT_H

#include "medialpart.h"

/* A printed run ends at a corner turning more than this (the cosine of
 * 30 degrees): gentler turns are passed at speed, as a planner's junction
 * speed lets them. */
#define MP_ROBOT_CORNER 0.866
/* Rounds of robots added for reach (mp_partition) before unreachable. */
#define MP_REACH_ROUNDS 8

/* Fills c's reach_mm (from c->from), toolpath_mm, travel_mm and time_s
 * from its polygons and islands.  MP_OK, MP_ENOMEM or MP_EGEOM. */
int mp__robot_cell(const mp_robot *rb, mp_cell *c, mp_error *err);

#endif
