/*
 * slicing.c - a mesh cut into layers (mesh.h, mp_mesh_slice): CGAL's
 * slicer's polylines at a height, cleaned, closed by repair where the mesh
 * is open, their loops nested into polygons with holes (nest.h), rings
 * that cross united.
 */
#include "mesh.h"
#include "mesh_private.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"
#include "geom.h"
#include "nest.h"
#include "repair.h"
#include "validate.h"

void mp_slice_clear(mp_slice *s)
{
    free(s->polys), free(s->rings), free(s->pts);
    memset(s, 0, sizeof *s);
}

static double ring_area(const mp_pt *p, size_t n)
{
    double a = 0;
    for (size_t i = 0, j = n - 1; i < n; j = i++) a += (p[j].x - p[0].x) * (p[i].y - p[0].y) - (p[i].x - p[0].x) * (p[j].y - p[0].y);
    return a / 2;
}

/* Removes from ring p[0..n) points within eps of the one before (cyclic)
 * and spikes (a point whose neighbours coincide): the cut of a plane
 * through or very near a mesh vertex.  Returns the new count. */
static size_t clean_ring(mp_pt *p, size_t n, double eps)
{
    int changed = 1;
    while (changed && n >= 3) {
        changed = 0;
        size_t m = 0;
        for (size_t i = 0; i < n; i++) {
            mp_pt q = p[i];
            if (m && hypot(q.x - p[m - 1].x, q.y - p[m - 1].y) <= eps) {
                changed = 1;
                continue;
            }
            p[m++] = q;
        }
        while (m >= 2 && hypot(p[m - 1].x - p[0].x, p[m - 1].y - p[0].y) <= eps) m--, changed = 1;
        n = m;
        for (size_t i = 0; n >= 3 && i < n; i++) { /* a spike: a -> b -> a */
            mp_pt a = p[(i + n - 1) % n], c = p[(i + 1) % n];
            if (hypot(a.x - c.x, a.y - c.y) <= eps) {
                memmove(p + i, p + i + 1, sizeof *p * (n - i - 1));
                n--, changed = 1;
                break;
            }
        }
    }
    return n;
}

typedef mp__loop loop;

static int by_area(const void *a, const void *b)
{
    double x = fabs(((const loop *)a)->area), y = fabs(((const loop *)b)->area);
    return x > y ? -1 : x < y;
}

/* The loops of one cut into polygons with holes, by nesting (nest.h). */
static int nest(mp_slice *s, loop *L, size_t nl, const mp_ctx *ctx, mp_error *err)
{
    qsort(L, nl, sizeof *L, by_area);
    int rc = mp__nest(s->pts, L, nl, ctx, err);
    if (rc != MP_OK) return rc;
    size_t npoly = 0;
    for (size_t k = 0; k < nl; k++) {
        if (L[k].depth % 2 == 0) L[k].poly = npoly++;
        else s->holes++;
    }
    s->polys = calloc(npoly ? npoly : 1, sizeof *s->polys);
    s->rings = calloc(nl ? nl : 1, sizeof *s->rings);
    size_t *count = calloc(npoly ? npoly : 1, sizeof *count), *at = calloc(npoly ? npoly : 1, sizeof *at);
    if (!s->polys || !s->rings || !count || !at) {
        free(count), free(at);
        return mp__seterr(err, MP_ENOMEM, "out of memory slicing the mesh");
    }
    for (size_t k = 0; k < nl; k++) count[L[k].depth % 2 ? L[L[k].parent].poly : L[k].poly]++;
    for (size_t p = 1; p < npoly; p++) at[p] = at[p - 1] + count[p - 1];
    for (size_t p = 0; p < npoly; p++) s->polys[p].rings = s->rings + at[p], s->polys[p].nrings = 0;
    for (size_t pass = 0; pass < 2; pass++) /* outer ring first, then its holes */
        for (size_t k = 0; k < nl; k++) {
            int hole = L[k].depth % 2;
            if ((size_t)hole != pass) continue;
            mp_polygon_in *poly = &s->polys[hole ? L[L[k].parent].poly : L[k].poly];
            mp_ring_in *r = (mp_ring_in *)&poly->rings[poly->nrings++];
            r->pts = s->pts + L[k].first, r->n = L[k].n;
            s->area += hole ? -fabs(L[k].area) : fabs(L[k].area);
        }
    free(count), free(at);
    s->layer.polys = s->polys, s->layer.npolys = npoly;
    return MP_OK;
}

/* The cut at z; a plane through vertices or edges of the mesh may leave
 * a polyline open, so then the plane is moved by MP_MESH_NUDGE of the
 * mesh's extent, up then down, ten times more each try (*at gets the
 * height cut).  Returns MP_OK, MP_ENOMEM or MP_EGEOM. */
static int cut(const mp_mesh *m, int axis, double z, double **xy, size_t *npts, size_t **off, int **open,
               size_t *nlines, double *at, mp_error *err)
{
    double span = m->hi[axis] - m->lo[axis], d = 0;
    for (int t = 0;; t++) {
        char msg[256] = "";
        *at = z + d;
        int g = mp_geom_slice(m->slicer, axis, *at, xy, npts, off, open, nlines, msg, sizeof msg);
        if (g != MP_GEOM_OK)
            return mp__seterr(err, g == MP_GEOM_ENOMEM ? MP_ENOMEM : MP_EGEOM, "slicing at %g: %s", z, msg);
        int closed = 1;
        for (size_t k = 0; k < *nlines; k++) closed &= !(*open)[k];
        if (closed || t == 5 || m->open) return MP_OK; /* (an open mesh's cuts are open: repair.h joins them) */
        free(*xy), free(*off), free(*open);
        *xy = NULL, *off = NULL, *open = NULL;
        d = (t % 2 ? -1 : 1) * MP_MESH_NUDGE * span * pow(10, t / 2);
    }
}

/* Points a .. b - 1 of xy as a loop of s (cleaned; noise dropped). */
static int add_loop(mp_slice *s, const double *xy, size_t a, size_t b, double eps, double tiny, loop *L, size_t *nl,
                    size_t *np)
{
    size_t first = *np;
    for (size_t i = a; i < b; i++) s->pts[(*np)++] = (mp_pt){xy[2 * i], xy[2 * i + 1]};
    size_t n = clean_ring(s->pts + first, *np - first, eps);
    *np = first + n;
    double area = n >= 3 ? ring_area(s->pts + first, n) : 0;
    if (n < 3 || !(fabs(area) > tiny)) {
        *np = first, s->dropped++;
        return MP_OK;
    }
    L[(*nl)++] = (loop){first, n, area, -1, 0, 0};
    return MP_OK;
}

/* A section whose rings cross (the mesh crosses itself there) replaced by
 * their union (repair.h); any other fault is the partition's to report. */
static int unite_if_crossed(mp_slice *s, mp_error *err)
{
    mp__layer *l = NULL;
    mp_error e;
    int code = s->layer.npolys ? mp__layer_build(&s->layer, &l, &e) : MP_OK;
    mp__layer_free(l);
    if (code == MP_ENOMEM) return mp__seterr(err, MP_ENOMEM, "out of memory checking the section");
    if (code == MP_OK || !mp__repair_crossing(code)) return MP_OK;
    mp_pt *pts = NULL;
    mp_ring_in *rings = NULL;
    mp_polygon_in *polys = NULL;
    mp_layer_in out;
    int rc = mp__repair_unite(&s->layer, &pts, &rings, &polys, &out, err);
    if (rc != MP_OK) return rc;
    free(s->pts), free(s->rings), free(s->polys);
    s->pts = pts, s->rings = rings, s->polys = polys, s->layer = out;
    s->united = 1, s->area_before = s->area, s->area = 0, s->holes = 0;
    for (size_t p = 0; p < out.npolys; p++)
        for (size_t r = 0; r < out.polys[p].nrings; r++)
            s->area += ring_area(out.polys[p].rings[r].pts, out.polys[p].rings[r].n), s->holes += r > 0;
    return MP_OK;
}

int mp_mesh_slice(const mp_mesh *m, int axis, double z, const mp_ctx *ctx, mp_slice *s, mp_error *err)
{
    memset(s, 0, sizeof *s);
    s->layer.z = z, s->layer.has_z = 1;
    if (axis < 0 || axis > 2) return mp__seterr(err, MP_EPARAM, "axis: expected x, y or z");
    double *xy = NULL, at = z;
    size_t npts = 0, *off = NULL, nlines = 0;
    int *open = NULL;
    int rc = cut(m, axis, z, &xy, &npts, &off, &open, &nlines, &at, err);
    if (rc != MP_OK) return rc;
    s->cut_at = at;
    loop *L = malloc(sizeof *L * (nlines ? nlines : 1));
    s->pts = malloc(sizeof *s->pts * (npts ? npts : 1));
    if (!L || !s->pts) rc = mp__seterr(err, MP_ENOMEM, "out of memory slicing the mesh");
    double box[4] = {HUGE_VAL, HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (size_t i = 0; rc == MP_OK && i < npts; i++)
        box[0] = fmin(box[0], xy[2 * i]), box[1] = fmin(box[1], xy[2 * i + 1]), box[2] = fmax(box[2], xy[2 * i]),
        box[3] = fmax(box[3], xy[2 * i + 1]);
    double tiny = MP_MESH_SLIVER * (box[2] - box[0]) * (box[3] - box[1]);
    double eps = MP_MESH_SNAP * hypot(box[2] - box[0], box[3] - box[1]);
    size_t nl = 0, np = 0, nopen = 0, first_open = 0;
    for (size_t k = 0; rc == MP_OK && k < nlines; k++) {
        if (open[k]) {
            if (!nopen++) first_open = k;
            continue;
        }
        rc = add_loop(s, xy, off[k], off[k + 1] - 1, eps, tiny, L, &nl, &np); /* (the closing point is not repeated) */
    }
    double *jxy = NULL;
    size_t *joff = NULL, nj = 0;
    if (rc == MP_OK && nopen) { /* the gaps of a cut that did not close, joined (repair.h) */
        double close = MP_REPAIR_CLOSE * hypot(box[2] - box[0], box[3] - box[1]);
        rc = mp__repair_join(xy, off, open, nlines, close, ctx, &jxy, &joff, &nj, &s->gaps_closed, &s->open_dropped, err);
        loop *L2 = rc == MP_OK ? realloc(L, sizeof *L * (nlines + nj + 1)) : NULL;
        mp_pt *p2 = rc == MP_OK ? realloc(s->pts, sizeof *p2 * (npts + 1)) : NULL;
        if (L2) L = L2;
        if (p2) s->pts = p2;
        if (rc == MP_OK && (!L2 || !p2)) rc = mp__seterr(err, MP_ENOMEM, "out of memory closing the layer's gaps");
        for (size_t k = 0; rc == MP_OK && k < nj; k++) rc = add_loop(s, jxy, joff[k], joff[k + 1], eps, tiny, L, &nl, &np);
        if (rc == MP_OK && nl == 0)
            rc = mp__seterr(err, MP_EMESHOPEN, "the layer at %g does not close near (%.6g, %.6g): the mesh has a hole "
                            "there wider than %.3g mm (%g%% of the section), also cut %g away", z,
                            xy[2 * off[first_open]], xy[2 * off[first_open] + 1], close, 100 * MP_REPAIR_CLOSE, at - z);
    }
    if (rc == MP_OK) rc = nest(s, L, nl, ctx, err);
    if (rc == MP_OK) rc = unite_if_crossed(s, err);
    free(xy), free(off), free(open), free(L), free(jxy), free(joff);
    if (rc != MP_OK) {
        mp_slice_clear(s);
        s->layer.z = z, s->layer.has_z = 1;
    }
    return rc;
}
