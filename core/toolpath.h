/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * toolpath.h - the moves that print one zone of a cell (core toolpath;
 * internal to the core).
 *
 * A cell's toolpath is laid as robot.h measures it - `walls` perimeters,
 * the k-th the cell offset inwards by (k + 1/2) line widths, then infill
 * rows inside the last wall, line / infill mm apart - with two differences
 * a program needs: the rows lie on a grid fixed in the layer's frame (row
 * j at (j + 1/2) spacings), so that neighbouring cells' rows meet, and on
 * odd layers they run along y instead of x (infill 0/90 degrees).  Rows
 * are linked as slicers link them: one zig-zag while the next row starts
 * within two spacings of where the last ended, travel otherwise.
 *
 * mp__toolpath_zone lays the part of a cell's toolpath inside one zone of
 * it (a schedule task's geometry): the walls clipped to the zone, the rows
 * cut by it.  Moves are appended to an mp__toolpath, which owns them; the
 * caller frees it with mp__toolpath_free.  Lengths in mm (robot.h times
 * them).
 */
#ifndef MP_TOOLPATH_H
#define MP_TOOLPATH_H

#include "geom.h"
#include "medialpart.h"

/* The grid the offsets are computed on: this share of a line width. */
#define MP_TOOLPATH_GRID (1.0 / 4096)

/* The bead spacing: line - height (1 - pi/4), a tenth of the line at least. */
double mp__toolpath_spacing(const mp_robot *rb);
/* How far inside a cell's edge wall k's centre runs (k < walls: line / 2
 * + k spacings), and (k = walls) where the infill region starts: half a
 * spacing past the last wall's centre (0 without walls). */
double mp__toolpath_inset(const mp_robot *rb, int k);

typedef struct mp__move {
    mp_pt to;
    int print; /* 1: a printing move, 0: travel */
} mp__move;

typedef struct mp__toolpath {
    mp__move *m; /* n moves (owned) */
    size_t n, cap;
    mp_pt at;        /* where the last move ended */
    int started;     /* 0 until the first move */
    double print_mm, travel_mm;
} mp__toolpath;

/* A cell's walls and infill region, laid once for its zones (opaque). */
typedef struct mp__toolpath_cell mp__toolpath_cell;

/* Lays cell c's wall loops and infill region for robot rb (layer: its
 * index, odd layers' rows along y).  With lay (mp__toolpath_layer's: every
 * cell and island of the layer; NULL: none) the cell is first grown by
 * half of robot.seam_overlap into its neighbours, so that the walls and
 * rows along a seam lie that much nearer to it and the two robots' beads
 * overlap by seam_overlap; along the part's outline nothing changes.
 * MP_OK, MP_ENOMEM or MP_EGEOM. */
int mp__toolpath_cell_create(const mp_robot *rb, const mp_cell *c, int layer, const mp_geom_polys *lay,
                             mp__toolpath_cell **out, mp_error *err);

/* r's cells and islands on the toolpath's grid (line x MP_TOOLPATH_GRID
 * from 0, 0), for mp__toolpath_cell_create; free with
 * mp__toolpath_layer_free.  0, or -1 when memory runs out. */
int mp__toolpath_layer(const mp_result *r, mp_geom_polys *out);
void mp__toolpath_layer_free(mp_geom_polys *g);
void mp__toolpath_cell_free(mp__toolpath_cell *tc);

/* Appends to t the moves printing the part of tc inside zone (npolys
 * polygons, even-odd over their rings).  MP_OK or MP_ENOMEM. */
int mp__toolpath_zone(const mp__toolpath_cell *tc, const mp_cell_poly *zone, size_t npolys, mp__toolpath *t,
                      mp_error *err);

/* Appends to t the moves printing all of tc (no zone: robot.c's model
 * of a cell).  MP_OK or MP_ENOMEM. */
int mp__toolpath_whole(const mp__toolpath_cell *tc, mp__toolpath *t, mp_error *err);

void mp__toolpath_free(mp__toolpath *t);

#endif
