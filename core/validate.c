/*
 * validate.c - checks a layer and builds its normalised copy (validate.h).
 *
 * Self-intersections and ring crossings are found with a sweep over the
 * edges sorted by their smallest x; nesting (holes in outer rings, regions
 * apart) is decided with point-in-ring tests once no two edges cross.
 */
#include "validate.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"

typedef struct edge {
    double xmin, xmax, ymin, ymax;
    size_t ring, idx; /* ring, index of its first vertex in the ring */
} edge;

/* Scratch state while building: the layer plus the input vertex index of
 * each kept point, for messages. */
typedef struct builder {
    mp__layer *l;
    size_t *orig;
    mp_error *err;
} builder;

void mp__layer_free(mp__layer *l)
{
    if (!l) return;
    free(l->pts);
    free(l->ring_off);
    free(l->ring_poly);
    free(l->ring_hole);
    free(l->ring_s0);
    free(l);
}

/* p collinear with a-b: is it within the segment's box? */
static int within(mp_pt a, mp_pt b, mp_pt p)
{
    return fmin(a.x, b.x) <= p.x && p.x <= fmax(a.x, b.x) && fmin(a.y, b.y) <= p.y &&
           p.y <= fmax(a.y, b.y);
}

/* 1 if segments ab and cd share a point; *at gets one such point. */
static int seg_meet(mp_pt a, mp_pt b, mp_pt c, mp_pt d, mp_pt *at)
{
    double d1 = mp__orient(c, d, a), d2 = mp__orient(c, d, b);
    double d3 = mp__orient(a, b, c), d4 = mp__orient(a, b, d);
    if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) {
        double t = d1 / (d1 - d2);
        at->x = a.x + t * (b.x - a.x);
        at->y = a.y + t * (b.y - a.y);
        return 1;
    }
    if (d1 == 0 && within(c, d, a)) return *at = a, 1;
    if (d2 == 0 && within(c, d, b)) return *at = b, 1;
    if (d3 == 0 && within(a, b, c)) return *at = c, 1;
    if (d4 == 0 && within(a, b, d)) return *at = d, 1;
    return 0;
}

static size_t ring_n(const mp__layer *l, size_t k)
{
    return l->ring_off[k + 1] - l->ring_off[k];
}

static mp_pt ring_pt(const mp__layer *l, size_t k, size_t i)
{
    return l->pts[l->ring_off[k] + i % ring_n(l, k)];
}

double mp__ring_area(const mp__layer *l, size_t k)
{
    size_t n = ring_n(l, k);
    mp_pt o = ring_pt(l, k, 0);
    double a = 0;
    for (size_t i = 1; i + 1 < n; i++) a += mp__orient(o, ring_pt(l, k, i), ring_pt(l, k, i + 1));
    return a / 2;
}

double mp__layer_perimeter(const mp__layer *l)
{
    double s = 0;
    for (size_t k = 0; k < l->nrings; k++)
        for (size_t i = l->ring_off[k], b = l->ring_off[k + 1]; i < b; i++) {
            mp_pt u = l->pts[i], v = l->pts[i + 1 < b ? i + 1 : l->ring_off[k]];
            s += mp__len(v.x - u.x, v.y - u.y);
        }
    return s;
}

int mp__pt_in_ring(const mp_pt *r, size_t n, mp_pt p)
{
    int in = 0;
    for (size_t i = 0, j = n - 1; i < n; j = i++) {
        if ((r[i].y > p.y) != (r[j].y > p.y)) {
            double x = r[j].x + (p.y - r[j].y) * (r[i].x - r[j].x) / (r[i].y - r[j].y);
            if (x > p.x) in = !in;
        }
    }
    return in;
}

int mp__ring_contains(const mp__layer *l, size_t k, mp_pt p)
{
    return mp__pt_in_ring(l->pts + l->ring_off[k], ring_n(l, k), p);
}

/* Copies the input rings, dropping closing and repeated points, checking
 * finiteness, range and the vertex count. */
static int copy_rings(builder *b, const mp_layer_in *in)
{
    mp__layer *l = b->l;
    size_t total = 0, nrings = 0;
    if (!in || !in->polys || in->npolys == 0)
        return mp__seterr(b->err, MP_EGEOJSON, "the layer has no polygon");
    for (size_t p = 0; p < in->npolys; p++) {
        if (in->polys[p].nrings == 0 || !in->polys[p].rings)
            return mp__seterr(b->err, MP_EGEOJSON, "polygon %zu has no ring", p);
        nrings += in->polys[p].nrings;
        for (size_t r = 0; r < in->polys[p].nrings; r++) total += in->polys[p].rings[r].n;
    }
    if (total > MP_MAX_VERTICES)
        return mp__seterr(b->err, MP_ETOOLARGE, "the layer has %zu vertices; the limit is %d", total,
                          MP_MAX_VERTICES);
    if (nrings > MP_MAX_RINGS)
        return mp__seterr(b->err, MP_ETOOLARGE, "the layer has %zu rings; the limit is %d", nrings,
                          MP_MAX_RINGS);
    l->pts = malloc(sizeof *l->pts * (total + 1));
    b->orig = malloc(sizeof *b->orig * (total + 1));
    l->ring_off = malloc(sizeof *l->ring_off * (nrings + 1));
    l->ring_poly = malloc(sizeof *l->ring_poly * nrings);
    l->ring_hole = malloc(sizeof *l->ring_hole * nrings);
    l->ring_s0 = malloc(sizeof *l->ring_s0 * nrings);
    if (!l->pts || !b->orig || !l->ring_off || !l->ring_poly || !l->ring_hole || !l->ring_s0)
        return mp__seterr(b->err, MP_ENOMEM, "out of memory copying the layer");
    l->npolys = in->npolys;
    size_t k = 0, np = 0;
    for (size_t p = 0; p < in->npolys; p++) {
        for (size_t r = 0; r < in->polys[p].nrings; r++, k++) {
            const mp_ring_in *ri = &in->polys[p].rings[r];
            l->ring_off[k] = np;
            l->ring_poly[k] = p;
            l->ring_hole[k] = r > 0;
            for (size_t i = 0; i < ri->n; i++) {
                mp_pt q = ri->pts[i];
                if (!isfinite(q.x) || !isfinite(q.y))
                    return mp__seterr(b->err, MP_ENONFINITE, "ring %zu vertex %zu is not a finite number", k, i);
                if (fabs(q.x) > MP_MAX_COORD || fabs(q.y) > MP_MAX_COORD)
                    return mp__seterr(b->err, MP_ERANGE, "ring %zu vertex %zu (%g, %g) exceeds |%g| mm", k, i, q.x,
                                      q.y, MP_MAX_COORD);
                if (np > l->ring_off[k] && q.x == l->pts[np - 1].x && q.y == l->pts[np - 1].y) continue;
                b->orig[np] = i;
                l->pts[np++] = q;
            }
            if (np - l->ring_off[k] > 1 && l->pts[np - 1].x == l->pts[l->ring_off[k]].x &&
                l->pts[np - 1].y == l->pts[l->ring_off[k]].y)
                np--; /* closing point */
            if (np - l->ring_off[k] < 3)
                return mp__seterr(b->err, MP_EFEWVERTS, "ring %zu has %zu distinct vertices; at least 3 are needed",
                                  k, np - l->ring_off[k]);
        }
    }
    l->ring_off[k] = np;
    l->nrings = k;
    l->npts = np;
    return MP_OK;
}

static int cmp_edge(const void *a, const void *b)
{
    const edge *x = a, *y = b;
    if (x->xmin != y->xmin) return x->xmin < y->xmin ? -1 : 1;
    if (x->ring != y->ring) return x->ring < y->ring ? -1 : 1;
    return x->idx < y->idx ? -1 : x->idx > y->idx;
}

/* Reports that edges e and f meet at p. */
static int meet_error(builder *b, const edge *e, const edge *f, mp_pt p)
{
    const edge *lo = e->ring < f->ring || (e->ring == f->ring && e->idx < f->idx) ? e : f;
    const edge *hi = lo == e ? f : e;
    if (e->ring == f->ring)
        return mp__seterr(b->err, MP_ESELFX, "ring %zu self-intersects near (%.6g, %.6g): edges from vertex %zu and %zu",
                          lo->ring, p.x, p.y, b->orig[b->l->ring_off[lo->ring] + lo->idx],
                          b->orig[b->l->ring_off[hi->ring] + hi->idx]);
    return mp__seterr(b->err, MP_ECROSS, "ring %zu (edge from vertex %zu) and ring %zu (edge from vertex %zu) cross near (%.6g, %.6g)",
                      lo->ring, b->orig[b->l->ring_off[lo->ring] + lo->idx], hi->ring,
                      b->orig[b->l->ring_off[hi->ring] + hi->idx], p.x, p.y);
}

/* Checks one pair of edges that may be neighbours in a ring. */
static int check_pair(builder *b, const edge *e, const edge *f)
{
    const mp__layer *l = b->l;
    mp_pt a = ring_pt(l, e->ring, e->idx), a2 = ring_pt(l, e->ring, e->idx + 1);
    mp_pt c = ring_pt(l, f->ring, f->idx), c2 = ring_pt(l, f->ring, f->idx + 1);
    if (e->ring == f->ring) {
        size_t n = ring_n(l, e->ring);
        const edge *first = e->idx < f->idx ? e : f, *second = first == e ? f : e;
        int adjacent = second->idx == first->idx + 1 || (first->idx == 0 && second->idx == n - 1);
        if (adjacent && n > 3) {
            /* Neighbours share one vertex; they are wrong only when they fold back. */
            mp_pt p = second->idx == first->idx + 1 ? ring_pt(l, e->ring, first->idx)
                                                   : ring_pt(l, e->ring, second->idx);
            mp_pt v = ring_pt(l, e->ring, second->idx == first->idx + 1 ? second->idx : 0);
            mp_pt q = ring_pt(l, e->ring, second->idx == first->idx + 1 ? second->idx + 1 : 1);
            if (mp__orient(p, v, q) == 0 && (v.x - p.x) * (q.x - v.x) + (v.y - p.y) * (q.y - v.y) < 0)
                return meet_error(b, e, f, v);
            return MP_OK;
        }
        if (adjacent) { /* triangle: every pair of edges is adjacent */
            mp_pt p0 = ring_pt(l, e->ring, 0), p1 = ring_pt(l, e->ring, 1), p2 = ring_pt(l, e->ring, 2);
            if (mp__orient(p0, p1, p2) == 0)
                return mp__seterr(b->err, MP_EZEROAREA, "ring %zu encloses no area (vertices collinear)", e->ring);
            return MP_OK;
        }
    }
    mp_pt at;
    if (seg_meet(a, a2, c, c2, &at)) return meet_error(b, e, f, at);
    return MP_OK;
}

/* Sweep over all edges: no ring may touch itself or another ring. */
static int check_crossings(builder *b)
{
    const mp__layer *l = b->l;
    edge *es = malloc(sizeof *es * l->npts);
    if (!es) return mp__seterr(b->err, MP_ENOMEM, "out of memory checking intersections");
    size_t m = 0;
    for (size_t k = 0; k < l->nrings; k++) {
        for (size_t i = 0; i < ring_n(l, k); i++) {
            mp_pt p = ring_pt(l, k, i), q = ring_pt(l, k, i + 1);
            es[m++] = (edge){fmin(p.x, q.x), fmax(p.x, q.x), fmin(p.y, q.y), fmax(p.y, q.y), k, i};
        }
    }
    qsort(es, m, sizeof *es, cmp_edge);
    int rc = MP_OK;
    for (size_t i = 0; i < m && rc == MP_OK; i++) {
        for (size_t j = i + 1; j < m && es[j].xmin <= es[i].xmax && rc == MP_OK; j++) {
            if (es[j].ymin > es[i].ymax || es[j].ymax < es[i].ymin) continue;
            rc = check_pair(b, &es[i], &es[j]);
        }
    }
    free(es);
    return rc;
}

static void ring_bbox(const mp__layer *l, size_t k, double bb[4])
{
    bb[0] = bb[2] = l->pts[l->ring_off[k]].x;
    bb[1] = bb[3] = l->pts[l->ring_off[k]].y;
    for (size_t i = l->ring_off[k]; i < l->ring_off[k + 1]; i++) {
        bb[0] = fmin(bb[0], l->pts[i].x);
        bb[1] = fmin(bb[1], l->pts[i].y);
        bb[2] = fmax(bb[2], l->pts[i].x);
        bb[3] = fmax(bb[3], l->pts[i].y);
    }
}

/* Ring a lies inside ring b (rings do not touch, so one vertex decides). */
static int ring_in_ring(const mp__layer *l, size_t a, size_t b, double (*bb)[4])
{
    if (bb[a][0] < bb[b][0] || bb[a][1] < bb[b][1] || bb[a][2] > bb[b][2] || bb[a][3] > bb[b][3]) return 0;
    return mp__ring_contains(l, b, l->pts[l->ring_off[a]]);
}

/* Outer ring of region a lies in region b (inside its outer ring,
 * in no hole of it). */
static int region_in_region(const mp__layer *l, size_t outer_a, size_t outer_b, double (*bb)[4])
{
    if (!ring_in_ring(l, outer_a, outer_b, bb)) return 0;
    for (size_t h = outer_b + 1; h < l->nrings && l->ring_hole[h]; h++)
        if (ring_in_ring(l, outer_a, h, bb)) return 0;
    return 1;
}

static int check_nesting(builder *b)
{
    const mp__layer *l = b->l;
    double (*bb)[4] = malloc(sizeof *bb * l->nrings);
    if (!bb) return mp__seterr(b->err, MP_ENOMEM, "out of memory checking nesting");
    int rc = MP_OK;
    for (size_t k = 0; k < l->nrings; k++) ring_bbox(l, k, bb[k]);
    for (size_t k = 0; k < l->nrings && rc == MP_OK; k++) {
        if (!l->ring_hole[k]) continue;
        size_t outer = k;
        while (l->ring_hole[outer]) outer--;
        if (!ring_in_ring(l, k, outer, bb)) {
            mp_pt p = l->pts[l->ring_off[k]];
            rc = mp__seterr(b->err, MP_EHOLEOUT, "hole ring %zu (polygon %zu) vertex 0 (%.6g, %.6g) is outside its outer ring %zu",
                            k, l->ring_poly[k], p.x, p.y, outer);
            break;
        }
        for (size_t h = outer + 1; h < l->nrings && l->ring_hole[h] && rc == MP_OK; h++) {
            if (h != k && ring_in_ring(l, k, h, bb)) {
                mp_pt p = l->pts[l->ring_off[k]];
                rc = mp__seterr(b->err, MP_EHOLES, "hole ring %zu vertex 0 (%.6g, %.6g) lies inside hole ring %zu",
                                k, p.x, p.y, h);
            }
        }
    }
    for (size_t a = 0; a < l->nrings && rc == MP_OK; a++) {
        if (l->ring_hole[a]) continue;
        for (size_t c = 0; c < l->nrings && rc == MP_OK; c++) {
            if (c == a || l->ring_hole[c]) continue;
            if (region_in_region(l, a, c, bb)) {
                mp_pt p = l->pts[l->ring_off[a]];
                rc = mp__seterr(b->err, MP_EOVERLAP, "polygon %zu (ring %zu, vertex 0 at (%.6g, %.6g)) overlaps polygon %zu",
                                l->ring_poly[a], a, p.x, p.y, l->ring_poly[c]);
            }
        }
    }
    free(bb);
    return rc;
}

/* Reverses n points and their input indices in place. */
static void reverse(mp_pt *r, size_t *o, size_t n)
{
    for (size_t i = 0, j = n - 1; i < j; i++, j--) {
        mp_pt t = r[i];
        size_t u = o[i];
        r[i] = r[j];
        r[j] = t;
        o[i] = o[j];
        o[j] = u;
    }
}

/* Rotates ring k (already oriented) to start at its lowest vertex (least
 * x, then least y), so that a ring listed from another vertex or in the
 * other direction normalises to the same points in the same order; records
 * in ring_s0[k] the arc length from that start to the file's vertex 0. */
static void canonical_start(builder *b, size_t k)
{
    mp__layer *l = b->l;
    mp_pt *r = l->pts + l->ring_off[k];
    size_t *o = b->orig + l->ring_off[k], n = ring_n(l, k), m = 0;
    for (size_t i = 1; i < n; i++)
        if (r[i].x < r[m].x || (r[i].x == r[m].x && r[i].y < r[m].y)) m = i;
    if (m > 0) { /* rotate left by m: three reversals */
        reverse(r, o, m);
        reverse(r + m, o + m, n - m);
        reverse(r, o, n);
    }
    double s = 0;
    l->ring_s0[k] = 0;
    for (size_t i = 0; i < n && o[i] != 0; i++) {
        s += hypot(r[(i + 1) % n].x - r[i].x, r[(i + 1) % n].y - r[i].y);
        if (o[(i + 1) % n] == 0) l->ring_s0[k] = s;
    }
}

/* Sets l->centroid from the oriented rings (holes count negatively),
 * relative to the first vertex to keep the sums well conditioned. */
static void centroid(mp__layer *l)
{
    mp_pt o = l->pts[0];
    double cx = 0, cy = 0, a2 = 0;
    for (size_t k = 0; k < l->nrings; k++) {
        size_t n = ring_n(l, k);
        for (size_t i = 0; i < n; i++) {
            mp_pt p = ring_pt(l, k, i), q = ring_pt(l, k, i + 1);
            double px = p.x - o.x, py = p.y - o.y, qx = q.x - o.x, qy = q.y - o.y, w = px * qy - qx * py;
            cx += (px + qx) * w;
            cy += (py + qy) * w;
            a2 += w;
        }
    }
    l->centroid = (mp_pt){o.x + cx / (3 * a2), o.y + cy / (3 * a2)};
}

/* Orients outer rings counter-clockwise and holes clockwise, starts every
 * ring at its lowest vertex; computes the area and the bounding box. */
static int normalise(builder *b)
{
    mp__layer *l = b->l;
    l->area = 0;
    for (size_t k = 0; k < l->nrings; k++) {
        double a = mp__ring_area(l, k);
        double bb[4];
        ring_bbox(l, k, bb);
        double scale = (bb[2] - bb[0]) * (bb[3] - bb[1]);
        if (fabs(a) <= 1e-12 * scale || a == 0)
            return mp__seterr(b->err, MP_EZEROAREA, "ring %zu encloses no area (vertices collinear)", k);
        if ((a < 0) != (l->ring_hole[k] != 0)) {
            reverse(l->pts + l->ring_off[k], b->orig + l->ring_off[k], ring_n(l, k));
            a = -a;
        }
        canonical_start(b, k);
        l->area += a;
    }
    if (!(l->area > 0)) return mp__seterr(b->err, MP_EZEROAREA, "the layer has no area");
    centroid(l);
    ring_bbox(l, 0, l->bbox);
    for (size_t k = 1; k < l->nrings; k++) {
        double bb[4];
        ring_bbox(l, k, bb);
        l->bbox[0] = fmin(l->bbox[0], bb[0]);
        l->bbox[1] = fmin(l->bbox[1], bb[1]);
        l->bbox[2] = fmax(l->bbox[2], bb[2]);
        l->bbox[3] = fmax(l->bbox[3], bb[3]);
    }
    return MP_OK;
}

int mp__layer_build(const mp_layer_in *in, mp__layer **out, mp_error *err)
{
    *out = NULL;
    builder b = {calloc(1, sizeof(mp__layer)), NULL, err};
    if (!b.l) return mp__seterr(err, MP_ENOMEM, "out of memory");
    int rc = copy_rings(&b, in);
    if (rc == MP_OK) rc = check_crossings(&b);
    if (rc == MP_OK) rc = check_nesting(&b);
    if (rc == MP_OK) rc = normalise(&b);
    free(b.orig);
    if (rc != MP_OK) {
        mp__layer_free(b.l);
        return rc;
    }
    b.l->z = in->z;
    b.l->has_z = in->has_z;
    *out = b.l;
    return MP_OK;
}

static int cmp_pt(const void *a, const void *b)
{
    const mp_pt *p = a, *q = b;
    if (p->x != q->x) return p->x < q->x ? -1 : 1;
    return p->y < q->y ? -1 : p->y > q->y;
}

int mp__layer_hull(const mp__layer *l, mp__layer **out, mp_error *err)
{
    *out = NULL;
    size_t n = 0;
    for (size_t k = 0; k < l->nrings; k++)
        if (!l->ring_hole[k]) n += ring_n(l, k);
    mp_pt *p = malloc(sizeof *p * n), *h = malloc(sizeof *h * (2 * n + 1));
    if (!p || !h) {
        free(p);
        free(h);
        return mp__seterr(err, MP_ENOMEM, "out of memory building the convex hull");
    }
    n = 0;
    for (size_t k = 0; k < l->nrings; k++)
        if (!l->ring_hole[k])
            for (size_t i = l->ring_off[k]; i < l->ring_off[k + 1]; i++) p[n++] = l->pts[i];
    qsort(p, n, sizeof *p, cmp_pt);
    size_t m = 0; /* Andrew's monotone chain, counter-clockwise, collinear points dropped */
    for (size_t i = 0; i < n; i++) {
        while (m >= 2 && mp__orient(h[m - 2], h[m - 1], p[i]) <= 0) m--;
        h[m++] = p[i];
    }
    for (size_t i = n - 1, lo = m + 1; i-- > 0;) {
        while (m >= lo && mp__orient(h[m - 2], h[m - 1], p[i]) <= 0) m--;
        h[m++] = p[i];
    }
    m--; /* the last point repeats the first */
    mp_ring_in ring = {h, m};
    mp_polygon_in poly = {&ring, 1};
    mp_layer_in in = {&poly, 1, l->z, l->has_z};
    int rc = mp__layer_build(&in, out, err);
    free(p);
    free(h);
    return rc;
}
