/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * members.h - a whole part's members of a request (proto members): the
 * team, the mesh's placement and its slicing, in a table of the form of
 * the layer parameters' (MP_PARAMS, medialpart.h), from which the request
 * reader reads them, and the command line makes its part options, their
 * help and the documentation's list.
 *
 *   X(name, field, arg, type, lo, hi, bounds, default, unit, help)
 * as MP_PARAMS, the field one of mp_proto_members': name is the request's
 * member (and, '-' for '_', the option --NAME); rotate (degrees about z,
 * or [x, y, z]) and z (the list of heights) are read on their own.
 */
#ifndef MP_PROTO_MEMBERS_H
#define MP_PROTO_MEMBERS_H

#include <jansson.h>
#include <stddef.h>

#include "medialpart.h"

#define MP_PROTO_MEMBERS(X)                                                                                        \
    X("team", team, "N", MP_PARAM_INT, 1, MP_MAX_ROBOTS, MP_PARAM_NONE0, 0, "",                                     \
      "plan the part for a team of N robots: no layer uses more, and the robot ids are 0..N-1 on every layer "    \
      "(0: no team; medialpart part plans the recommended team when none is given)")                              \
    X("units", units, "U", MP_PARAM_WORD, 0, 5, 0, 0, "mm|cm|m|in|micron|ft",                                      \
      "the mesh's units (when none is given, a 3MF file's own, else mm)")                                          \
    X("scale", scale, "F", MP_PARAM_REAL, 0, 1e6, MP_PARAM_OPEN_LO, 1, "", "scale the mesh by F, after the units") \
    X("center", center, "", MP_PARAM_FLAG, 0, 1, 0, 0, "",                                                         \
      "the part centred on x = y = 0, its bottom on z = 0 (along the axis)")                                       \
    X("layer_height", layer_height, "H", MP_PARAM_REAL, 1e-3, 1e6, 0, 1, "mm",                                      \
      "slice the mesh every H, the first layer at H/2")                                                            \
    X("first_z", first_z, "Z", MP_PARAM_REAL, -1e7, 1e7, 0, 0, "mm", "the first layer's height instead of H/2 above the bottom") \
    X("axis", axis, "A", MP_PARAM_WORD, 0, 2, 0, 2, "x|y|z", "the build direction")

/* A part's members as values, one field per row (the table's second
 * column): a word is its index among the row's words, a flag 0 or 1;
 * given has bit k set when row k was given (else the field is the row's
 * default).  The CLI's options fill one, and the slicing members sent
 * to the planner are written from it (mp_proto_members_json), as the
 * daemon reads them from a request. */
typedef struct mp_proto_members {
#define MP__MFIELD(name, field, arg, type, lo, hi, bounds, def, unit, help) double field;
    MP_PROTO_MEMBERS(MP__MFIELD)
#undef MP__MFIELD
    unsigned given;
} mp_proto_members;

/* Every row at its default, none given. */
void mp_proto_members_init(mp_proto_members *m);
/* Row k's value v (checked by the caller), given. */
void mp_proto_members_set(mp_proto_members *m, size_t k, double v);
/* 1 when the row named name was given. */
int mp_proto_members_given(const mp_proto_members *m, const char *name);
/* The given rows as a request's members ({"layer_height": 0.2, "axis":
 * "z", "center": true, ...}; words by name); new reference, NULL when
 * memory runs out. */
json_t *mp_proto_members_json(const mp_proto_members *m);

/* The rows: k in [0, mp_proto_member_count()); NULL past the end. */
size_t mp_proto_member_count(void);
const mp_param_info *mp_proto_member_at(size_t k);
/* The row named name, or NULL; its index, or -1. */
const mp_param_info *mp_proto_member(const char *name);
int mp_proto_member_index(const char *name);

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
