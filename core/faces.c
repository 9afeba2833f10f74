/*
 * faces.c - the layer cut into faces (faces.h): the faces' pieces
 * (borders.h) sorted by face, their areas, centroids and neighbours, a
 * face cut in two mended, and the faces listed region by region.  grow.c
 * grows the cells over them.
 */
#include "faces_private.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"
#include "validate.h"

void mp__faces_free(mp__faces *f)
{
    if (!f) return;
    free(f->pt), free(f->mid), free(f->area), free(f->adj_off), free(f->adj), free(f->adj_len);
    free(f->seg), free(f->seg_off);
    free(f->heap), free(f->best), free(f->offer), free(f->lab), free(f->flab);
    free(f->stack), free(f->comp), free(f->keep), free(f->keep_area), free(f->carea);
    free(f->pface), free(f->pos), free(f->poff), free(f->pmx), free(f->pmy), free(f->pbox), free(f->bucket), free(f->bsite);
    free(f);
}

size_t mp__faces_count(const mp__faces *f)
{
    return f->n;
}

size_t mp__faces_in_region(const mp__faces *f, size_t p)
{
    return f->poff[p + 1] - f->poff[p];
}

double mp__faces_area(const mp__faces *f, size_t i)
{
    return f->area[i];
}

/* --- the face structure from the pieces --- */

static int cmp_seg(const void *a, const void *b)
{
    const mp__border *x = a, *y = b;
    if (x->face != y->face) return x->face < y->face ? -1 : 1;
    if (x->a.x != y->a.x) return x->a.x < y->a.x ? -1 : 1;
    if (x->a.y != y->a.y) return x->a.y < y->a.y ? -1 : 1;
    if (x->b.x != y->b.x) return x->b.x < y->b.x ? -1 : 1;
    return x->b.y < y->b.y ? -1 : x->b.y > y->b.y;
}

/* Sorts the pieces by face; computes the areas and the neighbours. */
static int index_pieces(mp__faces *f)
{
    mp__border *g = f->seg;
    size_t n = f->n, ns = f->nseg;
    mp__sort(g, ns, sizeof *g, cmp_seg);
    free(f->seg_off), free(f->area), free(f->mid), free(f->adj_off), free(f->adj), free(f->adj_len);
    f->seg_off = calloc(n + 1, sizeof *f->seg_off);
    f->area = calloc(n ? n : 1, sizeof *f->area);
    f->mid = calloc(n ? n : 1, sizeof *f->mid);
    f->adj_off = calloc(n + 1, sizeof *f->adj_off);
    f->adj = NULL, f->adj_len = NULL;
    if (!f->seg_off || !f->area || !f->mid || !f->adj_off) return -1;
    mp_pt o = {(f->l->bbox[0] + f->l->bbox[2]) / 2, (f->l->bbox[1] + f->l->bbox[3]) / 2};
    for (size_t k = 0; k < ns; k++) {
        double ax = g[k].a.x - o.x, ay = g[k].a.y - o.y, bx = g[k].b.x - o.x, by = g[k].b.y - o.y, w = ax * by - bx * ay;
        size_t i = g[k].face;
        f->seg_off[i + 1]++;
        f->area[i] += w / 2;
        f->mid[i].x += (ax + bx) * w, f->mid[i].y += (ay + by) * w;
        if (g[k].other != MP__BORDER_NONE && g[k].other != i) f->adj_off[i + 1]++;
    }
    for (size_t i = 0; i < n; i++) /* the centroid; the face's point for a degenerate face */
        f->mid[i] = f->area[i] > 0 ? (mp_pt){o.x + f->mid[i].x / (6 * f->area[i]), o.y + f->mid[i].y / (6 * f->area[i])}
                                   : f->pt[i];
    for (size_t i = 0; i < n; i++) f->seg_off[i + 1] += f->seg_off[i], f->adj_off[i + 1] += f->adj_off[i];
    size_t na = f->adj_off[n], *fill = malloc(sizeof *fill * (n + 1));
    f->adj = malloc(sizeof *f->adj * (na + 1));
    f->adj_len = malloc(sizeof *f->adj_len * (na + 1));
    if (!fill || !f->adj || !f->adj_len) {
        free(fill);
        return -1;
    }
    memcpy(fill, f->adj_off, sizeof *fill * (n + 1));
    for (size_t k = 0; k < ns; k++)
        if (g[k].other != MP__BORDER_NONE && g[k].other != g[k].face) {
            f->adj[fill[g[k].face]] = g[k].other;
            f->adj_len[fill[g[k].face]++] = mp__len(g[k].b.x - g[k].a.x, g[k].b.y - g[k].a.y);
        }
    free(fill);
    size_t w = 0;
    for (size_t i = 0; i < n; i++) { /* merge repeated neighbours (a ridge in several pieces) */
        size_t a0 = f->adj_off[i], a1 = f->adj_off[i + 1], start = w;
        for (size_t k = a0; k < a1; k++) {
            size_t j = f->adj[k], t = start;
            while (t < w && f->adj[t] != j) t++;
            if (t < w) {
                f->adj_len[t] += f->adj_len[k];
            } else {
                f->adj[w] = j;
                f->adj_len[w++] = f->adj_len[k];
            }
        }
        f->adj_off[i] = start;
    }
    f->adj_off[n] = w;
    return 0;
}

/* --- linking pieces into rings --- */

static int cmp_start(const void *a, const void *b)
{
    const mp__border *x = *(const mp__border *const *)a, *y = *(const mp__border *const *)b;
    if (x->a.x != y->a.x) return x->a.x < y->a.x ? -1 : 1;
    return x->a.y < y->a.y ? -1 : x->a.y > y->a.y;
}

/* Index of the first of sorted[0..n) starting at p, or n. */
static size_t find_start(mp__border *const *sorted, size_t n, mp_pt p)
{
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t m = (lo + hi) / 2;
        const mp__border *g = sorted[m];
        if (g->a.x < p.x || (g->a.x == p.x && g->a.y < p.y))
            lo = m + 1;
        else
            hi = m;
    }
    return lo < n && sorted[lo]->a.x == p.x && sorted[lo]->a.y == p.y ? lo : n;
}

/* Links the pieces g[0..n) into closed rings, turning as far left as
 * possible where several leave one point.  After the call g is sorted,
 * ring[k] is the ring of piece g[k] (-1: a dangling piece) and next[k] the
 * piece after it.  Returns the number of rings. */
static long link_rings(mp__border **g, size_t n, long *ring, size_t *next)
{
    mp__sort(g, n, sizeof *g, cmp_start);
    long nr = 0;
    for (size_t k = 0; k < n; k++) ring[k] = -2, next[k] = n; /* unused */
    for (size_t s0 = 0; s0 < n; s0++) {
        if (ring[s0] != -2) continue;
        size_t cur = s0, len = 0;
        for (;;) {
            ring[cur] = nr;
            len++;
            mp_pt end = g[cur]->b, din = {end.x - g[cur]->a.x, end.y - g[cur]->a.y};
            size_t best = n;
            double bestang = -HUGE_VAL;
            for (size_t k = find_start(g, n, end); k < n && g[k]->a.x == end.x && g[k]->a.y == end.y; k++) {
                if (ring[k] != -2 && k != s0) continue;
                mp_pt d = {g[k]->b.x - end.x, g[k]->b.y - end.y};
                double ang = atan2(din.x * d.y - din.y * d.x, din.x * d.x + din.y * d.y);
                if (k == s0) ang = -10; /* closing (angles are within pi) is the last resort at a pinch */
                if (ang > bestang) bestang = ang, best = k;
            }
            next[cur] = best;
            if (best == n || best == s0) break;
            cur = best;
        }
        if (next[cur] != s0 || len < 2) { /* dangling: not a ring */
            for (size_t k = 0; k < n; k++)
                if (ring[k] == nr) ring[k] = -1;
            continue;
        }
        nr++;
    }
    return nr;
}

/* Signed area of the pieces of one ring (about o, to keep the sums well
 * conditioned far from the origin). */
static double pieces_area(mp__border *const *g, const long *ring, size_t n, long r, mp_pt o)
{
    double a = 0;
    for (size_t k = 0; k < n; k++)
        if (ring[k] == r) a += (g[k]->a.x - o.x) * (g[k]->b.y - o.y) - (g[k]->b.x - o.x) * (g[k]->a.y - o.y);
    return a / 2;
}

/* The twin of piece g (face g->other's piece the other way round). */
static mp__border *twin(mp__faces *f, const mp__border *g)
{
    if (g->other == MP__BORDER_NONE || g->other == g->face) return NULL;
    for (size_t k = f->seg_off[g->other]; k < f->seg_off[g->other + 1]; k++) {
        mp__border *t = &f->seg[k];
        if (t->other == g->face && t->a.x == g->b.x && t->a.y == g->b.y && t->b.x == g->a.x && t->b.y == g->a.y) return t;
    }
    return NULL;
}

/* Gives every piece of a face that is cut off from the face's main region
 * (the largest) to the face across its longest ridge.  A face that gives
 * or takes pieces is left alone for the rest of the pass (its pieces are
 * no longer where the index says).  Returns the number of pieces moved,
 * -1 when memory runs out. */
static long repair_pass(mp__faces *f)
{
    size_t most = 0;
    long changed = 0;
    for (size_t i = 0; i < f->n; i++)
        if (f->seg_off[i + 1] - f->seg_off[i] > most) most = f->seg_off[i + 1] - f->seg_off[i];
    mp__border **g = malloc(sizeof *g * (most + 1));
    long *ring = malloc(sizeof *ring * (most + 1));
    size_t *next = malloc(sizeof *next * (most + 1));
    double *ar = malloc(sizeof *ar * (most + 1));
    char *busy = calloc(f->n ? f->n : 1, 1);
    mp_pt o = {(f->l->bbox[0] + f->l->bbox[2]) / 2, (f->l->bbox[1] + f->l->bbox[3]) / 2};
    if (!g || !ring || !next || !ar || !busy) {
        free(g), free(ring), free(next), free(ar), free(busy);
        return -1;
    }
    for (size_t i = 0; i < f->n; i++) {
        if (busy[i]) continue;
        size_t n = f->seg_off[i + 1] - f->seg_off[i];
        for (size_t k = 0; k < n; k++) g[k] = &f->seg[f->seg_off[i] + k];
        long nr = link_rings(g, n, ring, next), main = -1, outer = 0;
        for (long r = 0; r < nr; r++) {
            ar[r] = pieces_area(g, ring, n, r, o);
            if (ar[r] > 0) outer++;
            if (ar[r] > 0 && (main < 0 || ar[r] > ar[main])) main = r;
        }
        if (outer <= 1) continue;
        for (long r = 0; r < nr; r++) {
            if (ar[r] <= 0 || r == main) continue;
            size_t to = MP__BORDER_NONE;
            double longest = 0;
            int clear_ = 1;
            for (size_t k = 0; k < n; k++) {
                if (ring[k] != r || g[k]->other == MP__BORDER_NONE || g[k]->other == i) continue;
                clear_ &= !busy[g[k]->other];
                double len = mp__len(g[k]->b.x - g[k]->a.x, g[k]->b.y - g[k]->a.y);
                if (len > longest) longest = len, to = g[k]->other;
            }
            if (to == MP__BORDER_NONE || !clear_) continue; /* nothing beside it, or next pass */
            for (size_t k = 0; k < n; k++) {
                if (ring[k] != r) continue;
                mp__border *t = twin(f, g[k]);
                if (t) t->other = to;
                if (g[k]->other != MP__BORDER_NONE) busy[g[k]->other] = 1;
                g[k]->face = to;
                changed++;
            }
            busy[i] = busy[to] = 1;
        }
    }
    free(g), free(ring), free(next), free(ar), free(busy);
    return changed;
}

/* Repair passes until every face is in one piece (or a few passes). */
static int repair(mp__faces *f)
{
    for (int pass = 0; pass < 8; pass++) {
        long moved = repair_pass(f);
        if (moved < 0 || (moved > 0 && index_pieces(f))) return -1;
        if (moved == 0) break;
    }
    return 0;
}

/* --- building --- */

/* A fixed offset in [-0.3, 0.3) for grid point (row, col), coordinate c
 * (a lattice would line up with straight borders, whose faces would then
 * change hands a whole row at once).  Keyed on the point's place in the
 * grid, not its coordinates: the same shape moved or scaled gets the same
 * faces. */
static double jitter(long row, long col, int c, unsigned salt)
{
    uint64_t z = (uint64_t)row * 0x9E3779B97F4A7C15u ^ (uint64_t)col * 0xBF58476D1CE4E5B9u ^ (uint64_t)c ^
                 (uint64_t)salt * 0xD6E8FEB86659FD93u;
    z ^= z >> 31, z *= 0x94D049BB133111EBu, z ^= z >> 29;
    return ((double)(z >> 11) / 9007199254740992.0 - 0.5) * 0.6;
}

/* Points of a jittered triangular grid of step h inside the layer, at least h / 2
 * from its boundary, appended to *pts: with the boundary samples they cut
 * the layer into faces of about h^2 (mm^2) each.  Returns how many were
 * added, -1 when memory runs out. */
static long grid_points(const mp__faces *f, double h, unsigned salt, mp_pt **pts, size_t *npts)
{
    const double *bb = f->l->bbox;
    size_t cap = *npts, n = *npts;
    long added = 0;
    double dy = h * sqrt(3) / 2;
    for (long row = 0;; row++) {
        double y = bb[1] + dy * ((double)row + 0.5);
        if (y >= bb[3]) break;
        for (long col = 0;; col++) {
            double x = bb[0] + h * ((double)col + ((row & 1) ? 0.5 : 0.25));
            if (x >= bb[2]) break;
            mp_pt p = {x + jitter(row, col, 0, salt) * h, y + jitter(row, col, 1, salt) * h};
            if (!mp__bindex_inside(f->bi, p) || mp__bindex_dist(f->bi, p) < h / 2) continue;
            if (n == cap) {
                cap = 2 * cap + 16;
                mp_pt *q = realloc(*pts, sizeof *q * cap);
                if (!q) return -1;
                *pts = q;
            }
            (*pts)[n++] = p;
            added++;
        }
    }
    *npts = n;
    return added;
}

/* The scratch arrays of mp__faces_grow. */
static int scratch(mp__faces *f)
{
    size_t n = f->n ? f->n : 1;
    f->heap_cap = 4 * (f->adj_off[f->n] + f->n) + 16;
    f->heap = malloc(sizeof *f->heap * f->heap_cap);
    f->best = malloc(sizeof *f->best * n), f->offer = malloc(sizeof *f->offer * n);
    f->lab = malloc(sizeof *f->lab * n), f->flab = malloc(sizeof *f->flab * n);
    f->stack = malloc(sizeof *f->stack * n), f->comp = malloc(sizeof *f->comp * n);
    f->keep = malloc(sizeof *f->keep * n), f->keep_area = malloc(sizeof *f->keep_area * n);
    f->carea = malloc(sizeof *f->carea * n);
    return !f->carea || !f->heap || !f->best || !f->offer || !f->lab || !f->flab || !f->stack || !f->comp || !f->keep ||
           !f->keep_area || f->n >= INT32_MAX;
}

/* The region of every face (spread from the boundary samples' faces over
 * the adjacency: faces never border across regions), and the faces listed
 * region by region. */
static int by_region(mp__faces *f)
{
    const mp__layer *l = f->l;
    size_t n = f->n, np = l->npolys, *region = malloc(sizeof *region * (n ? n : 1)), top = 0;
    f->nregion = np;
    f->poff = calloc(np + 3, sizeof *f->poff); /* regions 0 .. np - 1 and np: none */
    f->pface = malloc(sizeof *f->pface * (n ? n : 1));
    f->pmx = malloc(sizeof *f->pmx * (n ? n : 1)), f->pmy = malloc(sizeof *f->pmy * (n ? n : 1));
    if (!region || !f->poff || !f->pface || !f->pmx || !f->pmy) {
        free(region);
        return -1;
    }
    for (size_t i = 0; i < n; i++) region[i] = i < f->s->n ? l->ring_poly[f->s->ring[i]] : np;
    for (size_t i = 0; i < f->s->n && i < n; i++) f->stack[top++] = i;
    while (top > 0) {
        size_t i = f->stack[--top];
        for (size_t a = f->adj_off[i]; a < f->adj_off[i + 1]; a++)
            if (region[f->adj[a]] == np) region[f->adj[a]] = region[i], f->stack[top++] = f->adj[a];
    }
    for (size_t i = 0; i < n; i++) f->poff[region[i] + 2]++; /* a face no sample reaches is in no region */
    for (size_t p = 0; p <= np; p++) f->poff[p + 2] += f->poff[p + 1];
    f->pos = malloc(sizeof *f->pos * (n ? n : 1));
    if (!f->pos) {
        free(region);
        return -1;
    }
    for (size_t i = 0; i < n; i++) f->pos[i] = f->poff[region[i] + 1], f->pface[f->poff[region[i] + 1]++] = i;
    for (size_t q = 0; q < n; q++) f->pmx[q] = f->mid[f->pface[q]].x, f->pmy[q] = f->mid[f->pface[q]].y;
    f->pbox = malloc(sizeof *f->pbox * 4 * (np + 1));
    if (!f->pbox) {
        free(region);
        return -1;
    }
    for (size_t p = 0; p <= np; p++)
        f->pbox[4 * p] = f->pbox[4 * p + 1] = HUGE_VAL, f->pbox[4 * p + 2] = f->pbox[4 * p + 3] = -HUGE_VAL;
    for (size_t i = 0; i < n; i++) {
        double *b = f->pbox + 4 * region[i];
        mp_pt m = f->mid[i], q = i < f->s->n ? f->s->pts[i] : m;
        b[0] = fmin(b[0], fmin(m.x, q.x)), b[1] = fmin(b[1], fmin(m.y, q.y));
        b[2] = fmax(b[2], fmax(m.x, q.x)), b[3] = fmax(b[3], fmax(m.y, q.y));
    }
    free(region);
    return 0;
}

/* Builds the faces of points pts[0..n) (taken over) into f. */
static int build_pass(mp__faces *f, mp_pt *pts, size_t n, mp_error *err)
{
    mp__border *g;
    size_t ng;
    free(f->pt);
    f->pt = pts;
    f->n = n;
    int rc = mp__borders_cut(f->l, f->bi, f->s, pts, n, &g, &ng, err);
    if (rc != MP_OK) return rc;
    free(f->seg);
    f->seg = g;
    f->nseg = ng;
    if (index_pieces(f)) return mp__seterr(err, MP_ENOMEM, "out of memory building the faces");
    return MP_OK;
}

/* One try at the faces, the grid jittered by salt: MP_OK, MP_ENOMEM, or
 * MP_EGEOM when a face came out with no area (a construction that went
 * wrong on a degenerate configuration: *bad names the face). */
static int build_try(mp__faces *f, double grid_area, unsigned salt, size_t *bad, mp_error *err)
{
    const mp__samples *s = f->s;
    mp_pt *pts = malloc(sizeof *pts * (s->n ? s->n : 1));
    if (!pts) return mp__seterr(err, MP_ENOMEM, "out of memory building the faces");
    memcpy(pts, s->pts, sizeof *pts * s->n);
    size_t n = s->n;
    if (grid_area > 0 && grid_points(f, sqrt(grid_area), salt, &pts, &n) < 0) {
        free(pts);
        return mp__seterr(err, MP_ENOMEM, "out of memory building the faces");
    }
    int rc = build_pass(f, pts, n, err);
    if (rc != MP_OK) return rc;
    if (repair(f)) return mp__seterr(err, MP_ENOMEM, "out of memory building the faces");
    for (size_t i = 0; i < f->n; i++)
        if (!(f->area[i] > 0)) {
            *bad = i;
            return MP_EGEOM;
        }
    return MP_OK;
}

int mp__faces_build(const mp__layer *l, const mp__bindex *bi, const mp__samples *s, double grid_area,
                    mp__faces **out, mp_error *err)
{
    *out = NULL;
    mp__faces *f = calloc(1, sizeof *f);
    if (!f) return mp__seterr(err, MP_ENOMEM, "out of memory building the faces");
    f->l = l, f->bi = bi, f->s = s;
    int rc = MP_EGEOM;
    size_t bad = 0;
    for (unsigned salt = 0; salt < MP_FACES_TRIES && rc == MP_EGEOM; salt++) rc = build_try(f, grid_area, salt, &bad, err);
    if (rc == MP_EGEOM)
        rc = mp__seterr(err, MP_EGEOM,
                        "the faces of the placement could not be built: face %zu at (%.6g, %.6g) has area %.3g "
                        "mm^2 after %d tries with other grids (a construction fault: please send the layer)",
                        bad, f->pt[bad].x, f->pt[bad].y, f->area[bad], MP_FACES_TRIES);
    if (rc == MP_OK && (scratch(f) || by_region(f))) rc = mp__seterr(err, MP_ENOMEM, "out of memory building the faces");
    if (rc != MP_OK) {
        mp__faces_free(f);
        return rc;
    }
    *out = f;
    return MP_OK;
}
