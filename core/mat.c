/*
 * mat.c - MAT graph from the Voronoi diagram of the samples (mat.h).
 */
#include "mat.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "error.h"
#include "geom.h"

void mp__mat_free(mp__mat *m)
{
    if (!m) return;
    free(m->v);
    free(m->e);
    free(m->adj_off);
    free(m->adj);
    free(m);
}

static size_t uf_find(size_t *parent, size_t i)
{
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
}

static void uf_union(size_t *parent, size_t a, size_t b)
{
    a = uf_find(parent, a);
    b = uf_find(parent, b);
    if (a < b)
        parent[b] = a;
    else if (b < a)
        parent[a] = b; /* the smallest index represents the set */
}

typedef struct xkey {
    double x;
    size_t i;
} xkey;

/* qsort helpers: vertices by x, edges lexicographically. */
static int cmp_by_x(const void *a, const void *b)
{
    const xkey *p = a, *q = b;
    if (p->x != q->x) return p->x < q->x ? -1 : 1;
    return p->i < q->i ? -1 : p->i > q->i;
}

static int cmp_edge(const void *a, const void *b)
{
    const size_t *x = a, *y = b;
    if (x[0] != y[0]) return x[0] < y[0] ? -1 : 1;
    return x[1] < y[1] ? -1 : x[1] > y[1];
}

/* Angle subtended by samples p, q at point v, radians. */
static double subtended(mp_pt v, mp_pt p, mp_pt q)
{
    double R = hypot(p.x - v.x, p.y - v.y), c = hypot(q.x - p.x, q.y - p.y);
    if (R <= 0) return MP_PI;
    double h = c / (2 * R);
    return 2 * asin(h > 1 ? 1 : h);
}

/* Decides which ridges to keep; keep[i] set to 1 for kept ridges. */
static void filter_ridges(const mp__bindex *bi, const mp__samples *s, const double *vxy, size_t nv,
                          const mp_geom_ridge *rd, size_t nr, double min_angle, signed char *inside,
                          char *keep)
{
    memset(inside, -1, nv);
    for (size_t i = 0; i < nr; i++) {
        keep[i] = 0;
        mp_pt a = {vxy[2 * rd[i].v[0]], vxy[2 * rd[i].v[0] + 1]};
        mp_pt b = {vxy[2 * rd[i].v[1]], vxy[2 * rd[i].v[1] + 1]};
        mp_pt p = s->pts[rd[i].s[0]], q = s->pts[rd[i].s[1]];
        if (min_angle > 0 && fmax(subtended(a, p, q), subtended(b, p, q)) < min_angle) continue;
        for (int k = 0; k < 2; k++) {
            size_t v = rd[i].v[k];
            if (inside[v] < 0) inside[v] = (signed char)mp__bindex_inside(bi, (mp_pt){vxy[2 * v], vxy[2 * v + 1]});
        }
        if (!inside[rd[i].v[0]] || !inside[rd[i].v[1]]) continue;
        if (mp__bindex_hits(bi, a, b)) continue;
        keep[i] = 1;
    }
}

/* Merges used vertices closer than tol; parent[] holds the union-find. */
static int merge_vertices(const double *vxy, size_t nv, const char *used, double tol, size_t *parent)
{
    xkey *k = malloc(sizeof *k * (nv ? nv : 1));
    size_t m = 0;
    if (!k) return MP_ENOMEM;
    for (size_t i = 0; i < nv; i++) {
        parent[i] = i;
        if (used[i]) k[m++] = (xkey){vxy[2 * i], i};
    }
    qsort(k, m, sizeof *k, cmp_by_x);
    for (size_t a = 0; a < m; a++) {
        const double *pa = vxy + 2 * k[a].i;
        for (size_t b = a + 1; b < m && k[b].x - k[a].x <= tol; b++) {
            const double *pb = vxy + 2 * k[b].i;
            if (hypot(pb[0] - pa[0], pb[1] - pa[1]) <= tol) uf_union(parent, k[a].i, k[b].i);
        }
    }
    free(k);
    return MP_OK;
}

/* Builds the final graph from kept ridges and the merge forest. */
static int build_graph(mp__mat *m, const mp__bindex *bi, const double *vxy, size_t nv, const mp_geom_ridge *rd,
                       size_t nr, const char *keep, size_t *parent)
{
    size_t *newid = malloc(sizeof *newid * (nv ? nv : 1));
    size_t(*e)[2] = malloc(sizeof *e * (nr ? nr : 1));
    if (!newid || !e) goto nomem;
    size_t ne = 0;
    for (size_t i = 0; i < nr; i++) {
        if (!keep[i]) continue;
        size_t a = uf_find(parent, rd[i].v[0]), b = uf_find(parent, rd[i].v[1]);
        if (a == b) continue;
        e[ne][0] = a < b ? a : b;
        e[ne][1] = a < b ? b : a;
        ne++;
    }
    qsort(e, ne, sizeof *e, cmp_edge);
    size_t u = 0;
    for (size_t i = 0; i < ne; i++)
        if (u == 0 || e[i][0] != e[u - 1][0] || e[i][1] != e[u - 1][1]) e[u][0] = e[i][0], e[u][1] = e[i][1], u++;
    ne = u;
    for (size_t i = 0; i < nv; i++) newid[i] = (size_t)-1;
    for (size_t i = 0; i < ne; i++) newid[e[i][0]] = newid[e[i][1]] = 0;
    size_t n = 0;
    for (size_t i = 0; i < nv; i++)
        if (newid[i] == 0) newid[i] = n++;
    m->v = calloc(n ? n : 1, sizeof *m->v);
    m->adj_off = calloc(n + 1, sizeof *m->adj_off);
    m->adj = malloc(sizeof *m->adj * (2 * ne + 1));
    if (!m->v || !m->adj_off || !m->adj) goto nomem;
    for (size_t i = 0; i < nv; i++) {
        if (newid[i] == (size_t)-1) continue;
        mp_mat_vertex *v = &m->v[newid[i]];
        v->x = vxy[2 * i];
        v->y = vxy[2 * i + 1];
        v->r = mp__bindex_dist(bi, (mp_pt){v->x, v->y});
    }
    for (size_t i = 0; i < ne; i++) {
        e[i][0] = newid[e[i][0]];
        e[i][1] = newid[e[i][1]];
        m->v[e[i][0]].degree++;
        m->v[e[i][1]].degree++;
    }
    qsort(e, ne, sizeof *e, cmp_edge); /* renumbering keeps the order, but be sure */
    for (size_t i = 0; i < n; i++) m->adj_off[i + 1] = m->adj_off[i] + (size_t)m->v[i].degree;
    for (size_t i = 0; i < n; i++) newid[i] = m->adj_off[i];
    for (size_t i = 0; i < ne; i++) {
        m->adj[newid[e[i][0]]++] = e[i][1];
        m->adj[newid[e[i][1]]++] = e[i][0];
    }
    for (size_t i = 0; i < n; i++) m->branch_points += m->v[i].degree >= 3;
    m->nv = n;
    m->e = e;
    m->ne = ne;
    free(newid);
    return MP_OK;
nomem:
    free(newid);
    free(e);
    return MP_ENOMEM;
}

int mp__mat_build(const mp__layer *l, const mp__bindex *bi, const mp__samples *s,
                  double prune_angle_deg, const mp_ctx *ctx, mp__mat **out, mp_error *err)
{
    (void)l;
    *out = NULL;
    char msg[200] = "";
    double *xy = malloc(sizeof *xy * 2 * s->n), *vxy = NULL;
    mp_geom_ridge *rd = NULL;
    size_t nv = 0, nr = 0, *parent = NULL;
    signed char *inside = NULL;
    char *keep = NULL, *used = NULL;
    mp__mat *m = calloc(1, sizeof *m);
    int rc = MP_ENOMEM;
    if (!xy || !m) goto fail;
    for (size_t i = 0; i < s->n; i++) xy[2 * i] = s->pts[i].x, xy[2 * i + 1] = s->pts[i].y;
    int g = mp_geom_voronoi(xy, s->n, &vxy, &nv, &rd, &nr, msg, sizeof msg);
    if (g != MP_GEOM_OK) {
        rc = g == MP_GEOM_ENOMEM ? MP_ENOMEM : MP_EGEOM;
        mp__seterr(err, rc, "Voronoi diagram of %zu samples failed: %s", s->n, msg);
        goto out;
    }
    if ((rc = mp__interrupted(ctx, err)) != MP_OK) goto out;
    rc = MP_ENOMEM;
    inside = malloc(nv ? nv : 1);
    keep = malloc(nr ? nr : 1);
    used = calloc(nv ? nv : 1, 1);
    parent = malloc(sizeof *parent * (nv ? nv : 1));
    if (!inside || !keep || !used || !parent) goto fail;
    filter_ridges(bi, s, vxy, nv, rd, nr, prune_angle_deg * MP_PI / 180.0, inside, keep);
    for (size_t i = 0; i < nr; i++)
        if (keep[i]) used[rd[i].v[0]] = used[rd[i].v[1]] = 1;
    if (merge_vertices(vxy, nv, used, MP_MAT_MERGE_TOL * s->spacing, parent) != MP_OK) goto fail;
    if (build_graph(m, bi, vxy, nv, rd, nr, keep, parent) != MP_OK) goto fail;
    if (m->nv == 0) {
        rc = mp__seterr(err, MP_EGEOM, "the medial axis is empty (%zu samples, %zu Voronoi ridges): use more samples",
                        s->n, nr);
        goto out;
    }
    rc = MP_OK;
    *out = m;
    m = NULL;
    goto out;
fail:
    mp__seterr(err, MP_ENOMEM, "out of memory building the medial axis");
out:
    free(xy);
    free(vxy);
    free(rd);
    free(inside);
    free(keep);
    free(used);
    free(parent);
    mp__mat_free(m);
    return rc;
}
