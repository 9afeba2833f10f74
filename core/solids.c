/*
 * solids.c - the robots' cells as solids (medialpart.h, mp_solids): who
 * prints what, for a slicer's eyes (proto/threemf.h writes them as 3MF).
 *
 * Each polygon of a cell (its islands too) is triangulated (geom.h,
 * CGAL's constrained Delaunay triangulation), and becomes a prism: the
 * triangles at the slab's bottom (turned over) and top, a wall of two
 * triangles on every boundary edge the triangulation gives, so that every
 * prism is closed even where Clipper's rounding made a ring touch itself.
 * All of robot k's prisms are one mesh; a robot with none has none.
 */
#include "medialpart.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "array.h"
#include "errors.h"
#include "geom.h"

typedef struct mesh {
    double *xyz;
    size_t nv, capv;
    size_t *tri;
    size_t nt, capt;
} mesh;

#define OOM "out of memory building the solids"

static int geom_rc(int g, const char *msg, const char *what, mp_error *err)
{
    return mp__seterr(err, g == MP_GEOM_ENOMEM ? MP_ENOMEM : MP_EGEOM, "%s: %s", what, msg);
}

/* The prism of polygon p between z0 and z1, added to m. */
static int add_prism(mesh *m, const mp_cell_poly *p, double z0, double z1, mp_error *err)
{
    size_t total = 0, *len = malloc(sizeof *len * (p->nrings ? p->nrings : 1));
    for (size_t r = 0; len && r < p->nrings; r++) total += len[r] = p->rings[r].n;
    double *xy = len ? malloc(sizeof *xy * 2 * (total ? total : 1)) : NULL;
    for (size_t r = 0, at = 0; xy && r < p->nrings; r++)
        for (size_t i = 0; i < p->rings[r].n; i++, at++) xy[2 * at] = p->rings[r].pts[i].x, xy[2 * at + 1] = p->rings[r].pts[i].y;
    double *v = NULL;
    size_t nv = 0, *t = NULL, nt = 0, *e = NULL, ne = 0;
    char msg[256];
    int g = xy ? mp_geom_triangulate(xy, len, p->nrings, &v, &nv, &t, &nt, &e, &ne, msg, sizeof msg) : MP_GEOM_ENOMEM;
    int rc = g == MP_GEOM_OK ? MP_OK : geom_rc(g, xy ? msg : "out of memory", "triangulating a cell", err);
    size_t b = m->nv;
    if (rc == MP_OK && (mp__array_room((void **)&m->xyz, &m->capv, 3 * (b + 2 * nv), sizeof *m->xyz, 256) ||
                        mp__array_room((void **)&m->tri, &m->capt, 3 * (m->nt + 2 * nt + 2 * ne), sizeof *m->tri, 256)))
        rc = mp__seterr(err, MP_ENOMEM, OOM);
    for (size_t i = 0; rc == MP_OK && i < nv; i++) {
        double *lo = &m->xyz[3 * (b + i)], *hi = &m->xyz[3 * (b + nv + i)];
        lo[0] = hi[0] = v[2 * i], lo[1] = hi[1] = v[2 * i + 1], lo[2] = z0, hi[2] = z1;
    }
    size_t *o = rc == MP_OK ? &m->tri[3 * m->nt] : NULL;
    for (size_t i = 0; o && i < nt; i++, o += 6) { /* bottom turned over, top as it is */
        o[0] = b + t[3 * i], o[1] = b + t[3 * i + 2], o[2] = b + t[3 * i + 1];
        o[3] = b + nv + t[3 * i], o[4] = b + nv + t[3 * i + 1], o[5] = b + nv + t[3 * i + 2];
    }
    for (size_t i = 0; o && i < ne; i++, o += 6) { /* the inside on the edge's left: the wall faces right */
        size_t a0 = b + e[2 * i], b0 = b + e[2 * i + 1];
        o[0] = a0, o[1] = b0, o[2] = b0 + nv, o[3] = a0, o[4] = b0 + nv, o[5] = a0 + nv;
    }
    if (rc == MP_OK) m->nv += 2 * nv, m->nt += 2 * nt + 2 * ne;
    free(len), free(xy), free(v), free(t), free(e);
    return rc;
}

/* Robot id's prisms on every layer, into m. */
static int robot_mesh(const mp_result *const *layers, const double *z0, const double *z1, size_t n, size_t id, mesh *m,
                      mp_error *err)
{
    int rc = MP_OK;
    for (size_t k = 0; rc == MP_OK && k < n; k++)
        for (int c = 0; layers[k] && rc == MP_OK && c < layers[k]->robots; c++) {
            const mp_cell *cell = &layers[k]->cells[c];
            if (cell->robot != id) continue;
            for (size_t q = 0; rc == MP_OK && q < cell->npolys; q++) rc = add_prism(m, &cell->polys[q], z0[k], z1[k], err);
            for (size_t q = 0; rc == MP_OK && q < cell->nislands; q++)
                rc = add_prism(m, &cell->islands[q].poly, z0[k], z1[k], err);
        }
    return rc;
}

void mp_solids_free(mp_solid *s, size_t n)
{
    for (size_t k = 0; s && k < n; k++) free(s[k].xyz), free(s[k].tri);
    free(s);
}

int mp_solids(const mp_result *const *layers, const double *z0, const double *z1, size_t n, size_t team, mp_solid **out,
              size_t *count, mp_error *err)
{
    mp_solid *s = calloc(team ? team : 1, sizeof *s);
    int rc = s ? MP_OK : mp__seterr(err, MP_ENOMEM, OOM);
    size_t ns = 0;
    *out = NULL, *count = 0;
    for (size_t id = 0; rc == MP_OK && id < team; id++) {
        mesh m = {0};
        rc = robot_mesh(layers, z0, z1, n, id, &m, err);
        if (rc == MP_OK && m.nt) s[ns++] = (mp_solid){id, m.xyz, m.nv, m.tri, m.nt};
        else free(m.xyz), free(m.tri);
    }
    if (rc != MP_OK) mp_solids_free(s, ns);
    else *out = s, *count = ns;
    return rc;
}
