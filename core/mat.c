/*
 * mat.c - MAT graph from the Voronoi diagram of the samples (mat.h).
 */
#include "mat.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"
#include "geom.h"

void mp__mat_free(mp__mat *m)
{
    if (!m) return;
    free(m->v);
    free(m->e);
    free(m->adj_off);
    free(m->adj);
    free(m->rho);
    free(m->gen_off);
    free(m->gen);
    free(m->scratch_at);
    free(m->pieces);
    free(m->scratch);
    free(m);
}

/* The pieces of boundary within R of vertex v, with `held` marking those
 * that hold one of its generating samples; returns how many there are
 * (at most MP_MAT_MAX_PIECES are written to m->pieces). */
static size_t pieces_at(mp__mat *m, size_t v, mp_pt c, double R)
{
    size_t k = 0;
    for (size_t i = m->gen_off[v]; i < m->gen_off[v + 1]; i++) m->scratch_at[k++] = m->s->edge[m->gen[i]];
    return mp__bindex_pieces(m->bi, c, R, m->scratch_at, k, m->pieces, MP_MAT_MAX_PIECES, m->scratch);
}

/* Newton's method for the point equidistant from three pieces of boundary
 * (each the nearest point of its run of edges), from c.  Returns 1 and
 * sets *c, *r when it converges. */
static int equidistant(const mp__mat *m, const mp__piece *f[3], mp_pt *c, double *r)
{
    mp_pt x = *c;
    for (int it = 0; it < 40; it++) {
        double d[3];
        mp_pt nrm[3];
        for (int i = 0; i < 3; i++) {
            mp_pt p;
            d[i] = mp__bindex_piece_near(m->bi, f[i], x, &p);
            if (!(d[i] > 0)) return 0;
            nrm[i] = (mp_pt){(x.x - p.x) / d[i], (x.y - p.y) / d[i]};
        }
        /* d_i + n_i . D equal for all i: (n0 - n1) . D = d1 - d0, (n0 - n2) . D = d2 - d0 */
        double a = nrm[0].x - nrm[1].x, b = nrm[0].y - nrm[1].y, e = d[1] - d[0];
        double g = nrm[0].x - nrm[2].x, h = nrm[0].y - nrm[2].y, k = d[2] - d[0];
        double det = a * h - b * g;
        if (fabs(det) < 1e-9) return 0; /* two of them face the same way */
        mp_pt D = {(e * h - b * k) / det, (a * k - e * g) / det};
        x.x += D.x;
        x.y += D.y;
        if (mp__len(D.x, D.y) <= 1e-12 * (d[0] + mp__len(x.x, x.y))) {
            *c = x;
            *r = (d[0] + d[1] + d[2]) / 3;
            return 1;
        }
    }
    return 0;
}

/* Degree of vertex v (mat.h), moving v onto the exact junction first when
 * its generating samples lie on three or more pieces. */
static void settle(mp__mat *m, size_t v, int may_move)
{
    mp_mat_vertex *p = &m->v[v];
    mp_pt c = {p->x, p->y};
    double Rm = fmax(m->rho[v], p->r * (1 + MP_MAT_CONTACT_TOL)) * (1 + 1e-12);
    size_t np = pieces_at(m, v, c, Rm), held = 0;
    const mp__piece *f[3];
    for (size_t i = 0; i < np && i < MP_MAT_MAX_PIECES; i++)
        if (m->pieces[i].held) {
            if (held < 3) f[held] = &m->pieces[i];
            held++;
        }
    p->degree = held > 0 ? (int)held : 1; /* r is a boundary distance: something is touched */
    if (held < 3 || !may_move) return;
    mp__piece fs[3];
    for (int i = 0; i < 3; i++) fs[i] = *f[i], f[i] = &fs[i]; /* pieces_at below reuses m->pieces */
    mp_pt x = c;
    double r;
    if (!equidistant(m, f, &x, &r) || mp__len(x.x - c.x, x.y - c.y) > fmax(m->s->spacing, 0.05 * p->r) ||
        !mp__bindex_inside(m->bi, x) || mp__bindex_dist(m->bi, x) < r * (1 - MP_MAT_TOUCH_TOL))
        return; /* no junction of those pieces here: keep the sampled vertex */
    r = fmin(r, mp__bindex_dist(m->bi, x));
    np = pieces_at(m, v, x, r * (1 + MP_MAT_CONTACT_TOL));
    int deg = 0;
    for (size_t i = 0; i < np && i < MP_MAT_MAX_PIECES; i++) deg += m->pieces[i].d <= r * (1 + MP_MAT_TOUCH_TOL);
    p->x = x.x;
    p->y = x.y;
    p->r = r;
    p->degree = deg > 0 ? deg : 1;
}

/* 1 if no two of the generating samples of v are neighbours along the
 * boundary: v may be a junction (a branch vertex has two). */
static int maybe_junction(const mp__mat *m, size_t v)
{
    const size_t *g = m->gen + m->gen_off[v];
    size_t n = m->gen_off[v + 1] - m->gen_off[v];
    if (n > 3) return 1;
    for (size_t i = 0; i < n; i++)
        for (size_t j = i + 1; j < n; j++) {
            size_t a = g[i], b = g[j], k = m->s->ring[a];
            if (m->s->ring[b] != k) continue;
            size_t len = m->s->ring_off[k + 1] - m->s->ring_off[k], d = a > b ? a - b : b - a;
            if (d == 1 || d == len - 1) return 0;
        }
    return 1;
}

int mp__mat_degree(mp__mat *m, size_t v)
{
    if (m->v[v].degree == 0) settle(m, v, 0);
    return m->v[v].degree;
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

/* Sine of half the angle subtended by samples p, q at point v (1 when v
 * is on one of them): monotonic in the angle, so filters compare it with
 * sin(theta / 2) instead of taking an arcsine. */
static double half_sine(mp_pt v, mp_pt p, mp_pt q)
{
    double R = mp__len(p.x - v.x, p.y - v.y), c = mp__len(q.x - p.x, q.y - p.y);
    if (R <= 0) return 1;
    double h = c / (2 * R);
    return h > 1 ? 1 : h;
}

/* half_sine of the widest angle two of the three generating samples
 * vs[0..2] subtend at the vertex v. */
static double spread(mp_pt v, const mp__samples *s, const size_t *vs)
{
    double a = 0;
    for (int i = 0; i < 3; i++) a = fmax(a, half_sine(v, s->pts[vs[i]], s->pts[vs[(i + 1) % 3]]));
    return a;
}

/* Decides which ridges to keep; keep[i] set to 1 for kept ridges. */
static void filter_ridges(const mp__bindex *bi, const mp__samples *s, const double *vxy, size_t nv,
                          const mp_geom_ridge *rd, size_t nr, double min_sine, signed char *inside,
                          char *keep)
{
    memset(inside, -1, nv);
    for (size_t i = 0; i < nr; i++) {
        keep[i] = 0;
        if (rd[i].v[1] == MP_GEOM_RAY) continue; /* runs off to infinity: never medial */
        mp_pt a = {vxy[2 * rd[i].v[0]], vxy[2 * rd[i].v[0] + 1]};
        mp_pt b = {vxy[2 * rd[i].v[1]], vxy[2 * rd[i].v[1] + 1]};
        mp_pt p = s->pts[rd[i].s[0]], q = s->pts[rd[i].s[1]];
        if (min_sine > 0 && fmax(half_sine(a, p, q), half_sine(b, p, q)) < min_sine) continue;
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
            if (mp__len(pb[0] - pa[0], pb[1] - pa[1]) <= tol) uf_union(parent, k[a].i, k[b].i);
        }
    }
    free(k);
    return MP_OK;
}

/* The Voronoi output and what the filters decided, for build_graph. */
typedef struct vor {
    const double *vxy; /* 2 per vertex */
    const size_t *vs;  /* 3 generating samples per vertex */
    size_t nv;
    const mp_geom_ridge *rd;
    size_t nr;
    const char *keep;  /* per ridge */
    const char *used;  /* per vertex: on a kept ridge, or significant alone */
    size_t *parent;    /* merge forest over the used vertices */
} vor;

/* Builds the final graph: one vertex per merged cluster of used Voronoi
 * vertices (at its representative, with rho the largest distance to a
 * generating sample in the cluster), the kept ridges as edges. */
static int build_graph(mp__mat *m, const mp__samples *s, const vor *d)
{
    size_t nv = d->nv, nr = d->nr;
    size_t *newid = malloc(sizeof *newid * (nv ? nv : 1));
    size_t(*e)[2] = malloc(sizeof *e * (nr ? nr : 1));
    if (!newid || !e) goto nomem;
    size_t ne = 0;
    for (size_t i = 0; i < nr; i++) {
        if (!d->keep[i]) continue;
        size_t a = uf_find(d->parent, d->rd[i].v[0]), b = uf_find(d->parent, d->rd[i].v[1]);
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
    size_t n = 0;
    for (size_t i = 0; i < nv; i++) newid[i] = d->used[i] && uf_find(d->parent, i) == i ? n++ : (size_t)-1;
    m->v = calloc(n ? n : 1, sizeof *m->v);
    m->rho = calloc(n ? n : 1, sizeof *m->rho);
    m->adj_off = calloc(n + 1, sizeof *m->adj_off);
    m->adj = malloc(sizeof *m->adj * (2 * ne + 1));
    if (!m->v || !m->rho || !m->adj_off || !m->adj) goto nomem;
    for (size_t i = 0; i < nv; i++) {
        if (!d->used[i]) continue;
        size_t root = newid[uf_find(d->parent, i)];
        mp_pt c = {d->vxy[2 * i], d->vxy[2 * i + 1]}, q = s->pts[d->vs[3 * i]];
        m->rho[root] = fmax(m->rho[root], mp__len(q.x - c.x, q.y - c.y));
        if (newid[i] == (size_t)-1) continue;
        mp_mat_vertex *v = &m->v[newid[i]];
        v->x = c.x;
        v->y = c.y;
        v->r = mp__bindex_dist(m->bi, c);
    }
    for (size_t i = 0; i < n; i++) m->rho[i] = fmax(m->rho[i], m->v[i].r);
    m->gen_off = calloc(n + 1, sizeof *m->gen_off);
    if (!m->gen_off) goto nomem;
    for (size_t i = 0; i < nv; i++)
        if (d->used[i]) m->gen_off[newid[uf_find(d->parent, i)] + 1] += 3;
    size_t most = 0;
    for (size_t i = 0; i < n; i++) {
        most = most > m->gen_off[i + 1] ? most : m->gen_off[i + 1];
        m->gen_off[i + 1] += m->gen_off[i];
    }
    m->gen = malloc(sizeof *m->gen * (m->gen_off[n] + 1));
    m->scratch_at = malloc(sizeof *m->scratch_at * (most + 1));
    size_t *fill = calloc(n + 1, sizeof *fill);
    if (!m->gen || !m->scratch_at || !fill) {
        free(fill);
        goto nomem;
    }
    for (size_t i = 0; i < nv; i++) {
        if (!d->used[i]) continue;
        size_t root = newid[uf_find(d->parent, i)];
        for (int k = 0; k < 3; k++) m->gen[m->gen_off[root] + fill[root]++] = d->vs[3 * i + k];
    }
    free(fill);
    for (size_t i = 0; i < ne; i++) {
        e[i][0] = newid[e[i][0]];
        e[i][1] = newid[e[i][1]];
        m->adj_off[e[i][0] + 1]++;
        m->adj_off[e[i][1] + 1]++;
    }
    qsort(e, ne, sizeof *e, cmp_edge); /* renumbering keeps the order, but be sure */
    for (size_t i = 0; i < n; i++) m->adj_off[i + 1] += m->adj_off[i];
    for (size_t i = 0; i < n; i++) newid[i] = m->adj_off[i];
    for (size_t i = 0; i < ne; i++) {
        m->adj[newid[e[i][0]]++] = e[i][1];
        m->adj[newid[e[i][1]]++] = e[i][0];
    }
    for (size_t i = 0; i < n; i++) m->branch_points += m->adj_off[i + 1] - m->adj_off[i] >= 3;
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
    *out = NULL;
    char msg[200] = "";
    double *xy = malloc(sizeof *xy * 2 * s->n), *vxy = NULL;
    mp_geom_ridge *rd = NULL;
    size_t nv = 0, nr = 0, *parent = NULL, *vs = NULL;
    signed char *inside = NULL;
    char *keep = NULL, *used = NULL;
    mp__mat *m = calloc(1, sizeof *m);
    int rc = MP_ENOMEM;
    double theta = prune_angle_deg * MP_PI / 180.0;
    if (!xy || !m) goto fail;
    m->bi = bi;
    m->s = s;
    m->scratch = malloc(sizeof *m->scratch * (mp__bindex_entries(bi) + 1));
    m->pieces = malloc(sizeof *m->pieces * MP_MAT_MAX_PIECES);
    if (!m->scratch || !m->pieces) goto fail;
    for (size_t i = 0; i < s->n; i++) xy[2 * i] = s->pts[i].x, xy[2 * i + 1] = s->pts[i].y;
    int g = mp_geom_voronoi(xy, s->n, &vxy, &vs, &nv, &rd, &nr, msg, sizeof msg);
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
    double min_sine = sin(theta / 2);
    filter_ridges(bi, s, vxy, nv, rd, nr, min_sine, inside, keep);
    for (size_t i = 0; i < nr; i++)
        if (keep[i]) used[rd[i].v[0]] = used[rd[i].v[1]] = 1;
    for (size_t i = 0; i < nv; i++) { /* a vertex alone whose samples spread far enough: a circle's centre */
        mp_pt c = {vxy[2 * i], vxy[2 * i + 1]};
        if (used[i] || spread(c, s, vs + 3 * i) < min_sine) continue;
        if (inside[i] < 0) inside[i] = (signed char)mp__bindex_inside(bi, c);
        used[i] = inside[i] && mp__bindex_dist(bi, c) > 0;
    }
    if (merge_vertices(vxy, nv, used, MP_MAT_MERGE_TOL * s->spacing, parent) != MP_OK) goto fail;
    vor d = {vxy, vs, nv, rd, nr, keep, used, parent};
    if (build_graph(m, s, &d) != MP_OK) goto fail;
    for (size_t v = 0; v < m->nv; v++) /* junctions move: before anyone reads a position */
        if (maybe_junction(m, v)) settle(m, v, 1);
    if (m->nv == 0) { /* no Voronoi vertex inside: samples too far apart for the layer's width */
        double perim = 0;
        for (size_t k = 0; k < s->nrings; k++) perim += s->perim[k];
        double width = 2 * l->area / perim; /* of a thin layer */
        double need = ceil(2 * perim / width);
        rc = mp__seterr(err, MP_ETHIN,
                        "the layer is about %.3g mm wide and its %zu boundary samples are %.3g mm apart, so its "
                        "medial axis is empty; it needs a spacing of %.3g mm or less (%.3g samples%s)",
                        width, s->n, s->spacing, width / 2, need,
                        need > MP_MAX_SAMPLES ? ", more than the limit of " MP_STR(MP_MAX_SAMPLES) : "");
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
    free(vs);
    free(rd);
    free(inside);
    free(keep);
    free(used);
    free(parent);
    mp__mat_free(m);
    return rc;
}
