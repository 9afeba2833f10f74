/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * threemf.h - solids as a 3MF package (proto threemf): the 3MF core
 * specification's three parts, [Content_Types].xml, _rels/.rels and
 * 3D/3dmodel.model, zipped by archive.h.
 *
 * One object per solid, named "robot K" after its robot, and one build
 * item each; millimetres; vertices to 6 decimals.  The same solids give
 * the same bytes (no UUIDs, fixed dates).  The caller keeps the solids;
 * the package is malloc'd and the caller frees it.
 */
#ifndef MP_PROTO_THREEMF_H
#define MP_PROTO_THREEMF_H

#include <stddef.h>

#include "medialpart.h"

/* The n solids as a 3MF package into *out (*len bytes).  MP_OK, MP_ENOMEM
 * or MP_EINTERNAL (from the zip writer). */
int mp_proto_3mf(const mp_solid *s, size_t n, char **out, size_t *len, mp_error *err);

#endif
