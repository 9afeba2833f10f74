/*
 * nest.c - loops nested by rays through a grid of their edges (nest.h).
 */
#include "nest.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"

#define BIG_EDGE 256 /* cells: an edge whose box covers more is on a list every ray reads */

typedef struct grid {
    double x0, y0, w, h;     /* cell size w x h */
    size_t nx, ny;
    size_t *start, *count;   /* cell c: entries start[c] .. + count[c] */
    size_t *entry;           /* edges: the index of their first point */
    size_t *big, nbig;
    size_t *loop_of;         /* point -> loop */
} grid;

static void grid_free(grid *g)
{
    free(g->start), free(g->count), free(g->entry), free(g->big), free(g->loop_of);
}

static size_t col(const grid *g, double x)
{
    double f = (x - g->x0) / g->w;
    return f <= 0 ? 0 : f >= (double)(g->nx - 1) ? g->nx - 1 : (size_t)f;
}

static size_t row(const grid *g, double y)
{
    double f = (y - g->y0) / g->h;
    return f <= 0 ? 0 : f >= (double)(g->ny - 1) ? g->ny - 1 : (size_t)f;
}

/* The point after point i in its loop. */
static size_t next_pt(const mp__loop *L, const grid *g, size_t i)
{
    const mp__loop *l = &L[g->loop_of[i]];
    return i + 1 < l->first + l->n ? i + 1 : l->first;
}

/* The cells of the box of edge i -> j (columns c0..c1, rows r0..r1); returns how many. */
static size_t edge_cells(const grid *g, const mp_pt *pts, size_t i, size_t j, size_t *c0, size_t *c1, size_t *r0,
                         size_t *r1)
{
    *c0 = col(g, fmin(pts[i].x, pts[j].x)), *c1 = col(g, fmax(pts[i].x, pts[j].x));
    *r0 = row(g, fmin(pts[i].y, pts[j].y)), *r1 = row(g, fmax(pts[i].y, pts[j].y));
    return (*c1 - *c0 + 1) * (*r1 - *r0 + 1);
}

static int grid_build(grid *g, const mp_pt *pts, const mp__loop *L, size_t nl)
{
    size_t np = 0;
    double x1 = -HUGE_VAL, y1 = -HUGE_VAL;
    memset(g, 0, sizeof *g);
    g->x0 = g->y0 = HUGE_VAL;
    for (size_t k = 0; k < nl; k++) np = L[k].first + L[k].n > np ? L[k].first + L[k].n : np;
    g->loop_of = malloc(sizeof *g->loop_of * (np ? np : 1));
    if (!g->loop_of) return -1;
    size_t ne = 0;
    for (size_t k = 0; k < nl; k++)
        for (size_t i = L[k].first; i < L[k].first + L[k].n; i++, ne++) {
            g->loop_of[i] = k;
            g->x0 = fmin(g->x0, pts[i].x), g->y0 = fmin(g->y0, pts[i].y), x1 = fmax(x1, pts[i].x), y1 = fmax(y1, pts[i].y);
        }
    double side = sqrt((double)(ne ? ne : 1));
    g->nx = g->ny = side < 1 ? 1 : (size_t)side;
    g->w = (x1 - g->x0) / (double)g->nx, g->h = (y1 - g->y0) / (double)g->ny;
    if (!(g->w > 0)) g->w = 1;
    if (!(g->h > 0)) g->h = 1;
    size_t nc = g->nx * g->ny, c0, c1, r0, r1, total = 0;
    g->start = calloc(nc + 1, sizeof *g->start), g->count = calloc(nc, sizeof *g->count);
    g->big = malloc(sizeof *g->big * (ne ? ne : 1));
    if (!g->start || !g->count || !g->big) return -1;
    for (size_t k = 0; k < nl; k++)
        for (size_t i = L[k].first; i < L[k].first + L[k].n; i++) {
            size_t cells = edge_cells(g, pts, i, next_pt(L, g, i), &c0, &c1, &r0, &r1);
            if (cells > BIG_EDGE) continue;
            for (size_t r = r0; r <= r1; r++)
                for (size_t c = c0; c <= c1; c++) g->count[r * g->nx + c]++;
            total += cells;
        }
    for (size_t c = 0; c < nc; c++) g->start[c + 1] = g->start[c] + g->count[c], g->count[c] = 0;
    g->entry = malloc(sizeof *g->entry * (total ? total : 1));
    if (!g->entry) return -1;
    for (size_t k = 0; k < nl; k++)
        for (size_t i = L[k].first; i < L[k].first + L[k].n; i++) {
            size_t cells = edge_cells(g, pts, i, next_pt(L, g, i), &c0, &c1, &r0, &r1);
            if (cells > BIG_EDGE) {
                g->big[g->nbig++] = i;
                continue;
            }
            for (size_t r = r0; r <= r1; r++)
                for (size_t c = c0; c <= c1; c++) g->entry[g->start[r * g->nx + c] + g->count[r * g->nx + c]++] = i;
        }
    return 0;
}

/* Where edge i crosses the ray from p towards +x (half-open in y), or
 * -HUGE_VAL. */
static double crossing(const mp_pt *pts, size_t i, size_t j, mp_pt p)
{
    mp_pt a = pts[i], b = pts[j];
    if ((a.y > p.y) == (b.y > p.y)) return -HUGE_VAL;
    double x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
    return x > p.x ? x : -HUGE_VAL;
}

static int by_value(const void *a, const void *b)
{
    size_t x = *(const size_t *)a, y = *(const size_t *)b;
    return x < y ? -1 : x > y;
}

static int add_hit(size_t **hits, size_t *n, size_t *cap, size_t loop)
{
    if (*n == *cap) {
        size_t nc = *cap ? 2 * *cap : 64, *h = realloc(*hits, sizeof *h * nc);
        if (!h) return -1;
        *hits = h, *cap = nc;
    }
    (*hits)[(*n)++] = loop;
    return 0;
}

/* Loop k's parent (the smallest loop before it that its ray crosses an
 * odd number of times) and depth (its parent's + 1); hits is room for
 * the crossings, grown as needed.  0, or -1 when memory runs out. */
static int place(const grid *g, const mp_pt *pts, mp__loop *L, size_t k, size_t **hits, size_t *cap)
{
    mp_pt p = pts[L[k].first];
    size_t n = 0, r = row(g, p.y);
    for (size_t c = col(g, p.x); c < g->nx; c++) {
        const size_t *list = g->entry + g->start[r * g->nx + c];
        for (size_t t = 0; t < g->count[r * g->nx + c]; t++) {
            size_t i = list[t], lp = g->loop_of[i];
            double x = lp >= k ? -HUGE_VAL : crossing(pts, i, next_pt(L, g, i), p);
            if (x != -HUGE_VAL && col(g, x) == c && add_hit(hits, &n, cap, lp)) return -1; /* (counted in one cell) */
        }
    }
    for (size_t t = 0; t < g->nbig; t++) {
        size_t i = g->big[t], lp = g->loop_of[i];
        if (lp < k && crossing(pts, i, next_pt(L, g, i), p) != -HUGE_VAL && add_hit(hits, &n, cap, lp)) return -1;
    }
    if (n) qsort(*hits, n, sizeof **hits, by_value);
    L[k].parent = -1;
    for (size_t i = 0; i < n;) {
        size_t j = i;
        while (j < n && (*hits)[j] == (*hits)[i]) j++;
        if ((j - i) % 2) L[k].parent = (long)(*hits)[i]; /* (sorted: the last is the smallest loop) */
        i = j;
    }
    L[k].depth = L[k].parent < 0 ? 0 : L[L[k].parent].depth + 1;
    return 0;
}

int mp__nest(const mp_pt *pts, mp__loop *L, size_t nl, const mp_ctx *ctx, mp_error *err)
{
    grid g;
    size_t *hits = NULL, cap = 0;
    int rc = grid_build(&g, pts, L, nl) ? mp__seterr(err, MP_ENOMEM, "out of memory nesting the section's loops") : MP_OK;
    for (size_t k = 0; rc == MP_OK && k < nl; k++) {
        if (k % 256 == 0 && (rc = mp__interrupted(ctx, err)) != MP_OK) break;
        if (place(&g, pts, L, k, &hits, &cap)) rc = mp__seterr(err, MP_ENOMEM, "out of memory nesting the section's loops");
    }
    free(hits);
    grid_free(&g);
    return rc;
}
