/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * members.h - a whole part's members of a request (proto members): the
 * team, the mesh's placement and its slicing, in a table of the form of
 * the layer parameters' (MP_PARAMS, medialpart.h), from which the request
 * reader reads them, and the command line makes its part options, their
 * help and the documentation's list.
 *
 *   X(name, arg, type, lo, hi, bounds, default, unit, help)
 * as MP_PARAMS without a field: name is the request's member (and, '-'
 * for '_', the option --NAME); rotate (degrees about z, or [x, y, z]) and
 * z (the list of heights) are read on their own.
 */
#ifndef MP_PROTO_MEMBERS_H
#define MP_PROTO_MEMBERS_H

#include <jansson.h>
#include <stddef.h>

#include "medialpart.h"

#define MP_PROTO_MEMBERS(X)                                                                                        \
    X("team", "N", MP_PARAM_INT, 1, MP_MAX_ROBOTS, MP_PARAM_NONE0, 0, "",                                           \
      "plan the part for a team of N robots: no layer uses more, and the robot ids are 0..N-1 on every layer "    \
      "(0: no team; medialpart part plans the recommended team when none is given)")                              \
    X("units", "U", MP_PARAM_WORD, 0, 5, 0, 0, "mm|cm|m|in|micron|ft",                                             \
      "the mesh's units (when none is given, a 3MF file's own, else mm)")                                          \
    X("scale", "F", MP_PARAM_REAL, 0, 1e6, MP_PARAM_OPEN_LO, 1, "", "scale the mesh by F, after the units")       \
    X("center", "", MP_PARAM_FLAG, 0, 1, 0, 0, "",                                                                 \
      "the part centred on x = y = 0, its bottom on z = 0 (along the axis)")                                       \
    X("layer_height", "H", MP_PARAM_REAL, 1e-3, 1e6, 0, 1, "mm", "slice the mesh every H, the first layer at H/2")  \
    X("first_z", "Z", MP_PARAM_REAL, -1e7, 1e7, 0, 0, "mm", "the first layer's height instead of H/2 above the bottom") \
    X("axis", "A", MP_PARAM_WORD, 0, 2, 0, 2, "x|y|z", "the build direction")

/* The rows: k in [0, mp_proto_member_count()); NULL past the end. */
size_t mp_proto_member_count(void);
const mp_param_info *mp_proto_member_at(size_t k);
/* The row named name, or NULL. */
const mp_param_info *mp_proto_member(const char *name);

/* The value of row r from JSON j into *v (null: 0 for a row that has
 * none; a word: its index): MP_OK, or code with err "WHERE: expected
 * DESCRIPTION" when j is not one of r's values (where names it:
 * "params.alpha", "robot.walls", "units"). */
int mp_proto_param_read(const mp_param_info *r, const char *where, const json_t *j, int code, double *v, mp_error *err);

/* Member name, given as j (NULL: absent), into *v: 1 when given (null:
 * 0 for a row that has none), 0 when absent (*v the row's default), or
 * -1 with err set to code and "NAME: expected DESCRIPTION" when it is not
 * one of the row's values.  mp_proto_member_read: doc's member name. */
int mp_proto_member_value(const char *name, const json_t *j, int code, double *v, mp_error *err);
int mp_proto_member_read(const json_t *doc, const char *name, int code, double *v, mp_error *err);

/* A print's layers are its beads: a part cut every layer_height mm that a
 * line can print (at most MP_PROTO_MAX_BEAD x robot.line) has its beads
 * that high, when p's robot.height is the default's.  The one rule of
 * every front end (the CLI, partition_mesh, POST /v1/parts). */
#define MP_PROTO_MAX_BEAD 0.8 /* x the line: PrusaSlicer's bound for its nozzle */
void mp_proto_print_beads(mp_params *p, double layer_height);

#endif
