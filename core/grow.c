/*
 * grow.c - the GA's cells grown over the faces (faces.h): each face to
 * the site nearest it in power distance (a vector loop, or a bucket grid
 * for many sites), each cell's largest connected piece kept, the pieces
 * cut off given to a cell beside them; and the borders between cells.
 */
#include "faces_private.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static int below(const hentry *a, const hentry *b)
{
    if (a->key != b->key) return a->key < b->key;
    if (a->cell != b->cell) return a->cell < b->cell;
    return a->face < b->face;
}

static void hpush(hentry *h, size_t *n, hentry e)
{
    size_t i = (*n)++;
    while (i > 0 && below(&e, &h[(i - 1) / 2])) {
        h[i] = h[(i - 1) / 2];
        i = (i - 1) / 2;
    }
    h[i] = e;
}

static hentry hpop(hentry *h, size_t *n)
{
    hentry top = h[0], last = h[--*n];
    size_t i = 0;
    for (;;) {
        size_t l = 2 * i + 1, r = l + 1, m = i;
        const hentry *cur = &last;
        if (l < *n && below(&h[l], cur)) m = l, cur = &h[l];
        if (r < *n && below(&h[r], cur)) m = r;
        if (m == i) break;
        h[i] = h[m];
        i = m;
    }
    h[i] = last;
    return top;
}

/* Offers face j to cell k at its power distance, if that is the best
 * offer yet. */
static void push_power(mp__faces *f, size_t *nh, const size_t *site, const double *w, size_t j, int k,
                       const int *owner)
{
    if (owner[j] >= 0 || *nh >= f->heap_cap) return;
    mp_pt p = f->pt[site[k]];
    double dx = f->mid[j].x - p.x, dy = f->mid[j].y - p.y, key = dx * dx + dy * dy - (w ? w[k] : 0);
    if (key >= f->offer[j]) return;
    f->offer[j] = key;
    hpush(f->heap, nh, (hentry){key, j, k});
}

/* Site k at p with weight wk takes the points (x[q], y[q]) nearer to it
 * in power distance than bd[q]: branch-free, two points at a time with
 * the GCC/Clang vector extension where there is one. */
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
/* The loop below, built twice (AVX2 and plain SSE2) and chosen at load
 * time by the CPU (GCC's function multiversioning). */
#define MP_FACES_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define MP_FACES_CLONES
#endif

MP_FACES_CLONES
static void nearer(const double *restrict x, const double *restrict y, size_t n, mp_pt p, double wk, int64_t k,
                   double *restrict bd, int64_t *restrict lab)
{
    size_t q = 0;
#if defined(__GNUC__)
    typedef double v4d __attribute__((vector_size(32)));
    typedef int64_t v4i __attribute__((vector_size(32)));
    v4d px = {p.x, p.x, p.x, p.x}, py = {p.y, p.y, p.y, p.y}, w = {wk, wk, wk, wk};
    v4i kk = {k, k, k, k};
    for (; q + 4 <= n; q += 4) {
        v4d vx, vy, b;
        v4i l;
        memcpy(&vx, x + q, sizeof vx), memcpy(&vy, y + q, sizeof vy);
        memcpy(&b, bd + q, sizeof b), memcpy(&l, lab + q, sizeof l);
        v4d dx = vx - px, dy = vy - py, d = dx * dx + dy * dy - w;
        v4i closer = d < b;
        l = (l & ~closer) | (kk & closer);
        b = (v4d)(((v4i)d & closer) | ((v4i)b & ~closer));
        memcpy(bd + q, &b, sizeof b), memcpy(lab + q, &l, sizeof l);
    }
#endif
    for (; q < n; q++) {
        double dx = x[q] - p.x, dy = y[q] - p.y, d = dx * dx + dy * dy - wk;
        int64_t closer = -(int64_t)(d < bd[q]);
        lab[q] = (lab[q] & ~closer) | (k & closer);
        bd[q] = d < bd[q] ? d : bd[q];
    }
}

/* The bucket of coordinate v in a grid from lo with step c, g buckets. */
static size_t bucket_of(double v, double lo, double c, size_t g)
{
    double u = (v - lo) / c;
    return u <= 0 ? 0 : u >= (double)(g - 1) ? g - 1 : (size_t)u;
}

/* The same labels as nearer() over all sites, for many sites: the sites
 * in buckets of a grid over the region (about one per bucket), each face
 * looking at rings of buckets around its own until no site farther out
 * can be nearer; ties go to the lower site index, as in the scan.
 * Returns -1 (and does nothing) when memory runs out. */
static int nearest_grid(mp__faces *f, size_t region, const size_t *site, const double *w, size_t n)
{
    const double *bb = f->pbox + 4 * region;
    double c = sqrt((bb[2] - bb[0]) * (bb[3] - bb[1]) / (double)n);
    c = fmax(c, fmax(bb[2] - bb[0], bb[3] - bb[1]) / 1024); /* at most 1024 x 1024 buckets */
    if (!(c > 0)) return -1;
    size_t gx = (size_t)((bb[2] - bb[0]) / c) + 1, gy = (size_t)((bb[3] - bb[1]) / c) + 1, nb = gx * gy;
    if (nb + 1 > f->bucket_cap || n > f->bsite_cap) {
        size_t *a = realloc(f->bucket, sizeof *a * (nb + 1));
        if (a) f->bucket = a, f->bucket_cap = nb + 1;
        size_t *b = a ? realloc(f->bsite, sizeof *b * n) : NULL;
        if (b) f->bsite = b, f->bsite_cap = n;
        if (!a || !b) return -1;
    }
    size_t *start = f->bucket, *in = f->bsite, *cell = f->stack; /* stack: the sites' buckets, for now */
    double wmax = 0;
    memset(start, 0, sizeof *start * (nb + 1));
    for (size_t k = 0; k < n; k++) { /* counting sort of the sites by bucket */
        mp_pt p = f->pt[site[k]];
        size_t cx = bucket_of(p.x, bb[0], c, gx), cy = bucket_of(p.y, bb[1], c, gy);
        cell[k] = cy * gx + cx;
        start[cell[k] + 1]++;
        if (w && w[k] > wmax) wmax = w[k];
    }
    for (size_t b = 0; b < nb; b++) start[b + 1] += start[b];
    for (size_t k = 0; k < n; k++) in[start[cell[k]]++] = k; /* start[b] is now bucket b's end */
    for (size_t b = nb; b > 0; b--) start[b] = start[b - 1];
    start[0] = 0;
    for (size_t q = f->poff[region]; q < f->poff[region + 1]; q++) {
        double x = f->pmx[q], y = f->pmy[q], best = HUGE_VAL;
        size_t cx = bucket_of(x, bb[0], c, gx), cy = bucket_of(y, bb[1], c, gy), most = gx > gy ? gx : gy;
        int64_t lab = 0;
        for (size_t r = 0; r <= most; r++) { /* ring r: buckets at Chebyshev distance r */
            if (r > 0) { /* no site beyond: the nearest point outside rings 0 .. r - 1 is too far */
                double ux = x - bb[0], uy = y - bb[1], lo = (double)r - 1, hi = (double)r;
                double near = fmin(fmin(ux - ((double)cx - lo) * c, ((double)cx + hi) * c - ux),
                                   fmin(uy - ((double)cy - lo) * c, ((double)cy + hi) * c - uy));
                if (near > 0 && near * near - wmax > best) break;
            }
            size_t y0 = cy >= r ? cy - r : 0, y1 = cy + r < gy ? cy + r : gy - 1;
            size_t x0 = cx >= r ? cx - r : 0, x1 = cx + r < gx ? cx + r : gx - 1;
            for (size_t by = y0; by <= y1; by++) {
                int row = by + r == cy || by == cy + r; /* the ring's top or bottom: all of it */
                for (size_t bx = x0; bx <= x1; bx++) {
                    if (!row && bx + r != cx && bx != cx + r) continue; /* inside the ring: seen */
                    for (size_t e = start[by * gx + bx]; e < start[by * gx + bx + 1]; e++) {
                        size_t k = in[e];
                        mp_pt p = f->pt[site[k]];
                        double d = (x - p.x) * (x - p.x) + (y - p.y) * (y - p.y) - (w ? w[k] : 0);
                        if (d < best || (d == best && (int64_t)k < lab)) best = d, lab = (int64_t)k;
                    }
                }
            }
        }
        f->best[q] = best, f->lab[q] = lab;
    }
    return 0;
}

/* Cells from the n sites of one region: every face of the region first goes
 * to the site nearest its centroid in power distance |mid - p_k|^2 - w_k
 * (a loop over the region's faces in order, which the compiler vectorises);
 * each cell keeps the largest connected piece of its faces; the faces
 * left (pieces cut off by the layer's shape) are taken, in order of power
 * distance, by a cell beside them (a heap). */
void mp__faces_grow(mp__faces *f, size_t region, const size_t *site, const double *w, size_t n, int *owner,
                    double *areas)
{
    size_t q0 = f->poff[region], q1 = f->poff[region + 1], nh = 0, *stack = f->stack, top = 0, left = q1 - q0, nc = 0;
    const size_t *pf = f->pface;
    const double *mx = f->pmx, *my = f->pmy;
    double *bd = f->best, *keep_area = f->keep_area;
    int64_t *lab = f->lab;
    size_t *comp = f->comp, *keep = f->keep;
    for (size_t i = 0; i < f->n; i++) owner[i] = -1;
    for (size_t k = 0; k < n; k++) areas[k] = 0, keep[k] = (size_t)-1, keep_area[k] = -1;
    if (n <= MP_FACES_SCAN || nearest_grid(f, region, site, w, n)) { /* every site against every face */
        for (size_t q = q0; q < q1; q++) bd[q] = HUGE_VAL;
        for (size_t k = 0; k < n; k++)
            nearer(mx + q0, my + q0, q1 - q0, f->pt[site[k]], w ? w[k] : 0, (int64_t)k, bd + q0, lab + q0);
    }
    for (size_t k = 0; k < n; k++) lab[f->pos[site[k]]] = (int64_t)k; /* a site's face is its own: no cell is empty */
    for (size_t q = q0; q < q1; q++) comp[pf[q]] = (size_t)-1, f->flab[pf[q]] = (int)lab[q];
    const int *fl = f->flab;
    const size_t *adj_off = f->adj_off, *adj = f->adj;
    for (size_t q = q0; q < q1; q++) { /* the connected pieces of each label */
        size_t i0 = pf[q];
        if (comp[i0] != (size_t)-1) continue;
        int k = fl[i0];
        double a = 0;
        comp[i0] = nc, stack[top++] = i0;
        while (top > 0) {
            size_t i = stack[--top], e1 = adj_off[i + 1];
            a += f->area[i];
            for (size_t e = adj_off[i]; e < e1; e++) {
                size_t j = adj[e];
                if (fl[j] == k && comp[j] == (size_t)-1) comp[j] = nc, stack[top++] = j;
            }
        }
        if (a > keep_area[k]) keep_area[k] = a, keep[k] = nc;
        f->carea[nc++] = a;
    }
    for (size_t k = 0; k < n; k++) { /* the piece at the site, unless it is much the smaller */
        size_t c = comp[site[k]];
        if (fl[site[k]] == (int)k && f->carea[c] >= MP_FACES_SITE_PIECE * keep_area[k]) keep[k] = c;
    }
    for (size_t q = q0; q < q1; q++) {
        size_t i = pf[q];
        if (comp[i] == keep[fl[i]]) owner[i] = fl[i], areas[fl[i]] += f->area[i], left--;
    }
    if (left == 0) return;
    for (size_t q = q0; q < q1; q++) f->offer[pf[q]] = HUGE_VAL; /* the cut-off pieces */
    for (size_t q = q0; q < q1; q++) {
        size_t i = pf[q];
        if (owner[i] >= 0)
            for (size_t a = f->adj_off[i]; a < f->adj_off[i + 1]; a++)
                push_power(f, &nh, site, w, f->adj[a], owner[i], owner);
    }
    while (nh > 0) {
        hentry e = hpop(f->heap, &nh);
        if (owner[e.face] >= 0) continue;
        owner[e.face] = e.cell;
        areas[e.cell] += f->area[e.face];
        for (size_t a = f->adj_off[e.face]; a < f->adj_off[e.face + 1]; a++)
            push_power(f, &nh, site, w, f->adj[a], e.cell, owner);
    }
}

void mp__faces_borders(const mp__faces *f, const int *owner, size_t n, double *len)
{
    memset(len, 0, sizeof *len * n * n);
    for (size_t i = 0; i < f->n; i++)
        for (size_t a = f->adj_off[i]; a < f->adj_off[i + 1]; a++) {
            int k = owner[i], m = owner[f->adj[a]];
            if (k >= 0 && m >= 0 && k != m) len[(size_t)k * n + (size_t)m] += f->adj_len[a];
        }
}
