/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * nest.h - the loops of a cut nested by containment (core mesh; internal
 * to the core: mesh.c's).
 *
 * Each loop's depth is the number of other loops around its first point,
 * and its parent the smallest of them: a ray from the point towards +x
 * crosses a loop around it an odd number of times.  The loops' edges are
 * kept in a uniform grid (about one cell per edge), so that a ray visits
 * the cells of one row and the edges in them: about linear in the loops
 * for the sections of real parts, where testing every loop against every
 * larger one was quadratic (100,000 loops took minutes).  Loops are
 * assumed not to cross (crossings are the union's, repair.h).
 */
#ifndef MP_NEST_H
#define MP_NEST_H

#include <stddef.h>

#include "medialpart.h"

typedef struct mp__loop {
    size_t first, n; /* its points in the caller's array */
    double area;     /* signed */
    long parent;     /* the smallest loop around it, -1 none */
    int depth;       /* loops around it */
    size_t poly;     /* the caller's: outer loops' polygon index */
} mp__loop;

/* Sets parent and depth of L[0 .. nl - 1], sorted by |area| descending
 * (a loop's parent comes before it), whose points are in pts.  ctx's
 * cancel and deadline are checked as it goes.  MP_OK, MP_ENOMEM,
 * MP_ECANCELED or MP_EDEADLINE (err set). */
int mp__nest(const mp_pt *pts, mp__loop *L, size_t nl, const mp_ctx *ctx, mp_error *err);

#endif
