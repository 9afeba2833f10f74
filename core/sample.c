/*
 * sample.c - boundary sampling (sample.h).
 */
#include "sample.h"

#include <math.h>
#include <stdlib.h>

#include "errors.h"

void mp__samples_free(mp__samples *s)
{
    if (!s) return;
    free(s->pts);
    free(s->s);
    free(s->ring);
    free(s->edge);
    free(s->ring_off);
    free(s->perim);
    free(s);
}

static double dist(mp_pt a, mp_pt b)
{
    return hypot(b.x - a.x, b.y - a.y);
}

/* Number of samples per ring: proportional to perimeter, largest remainder,
 * at least MP_MIN_RING_SAMPLES each. */
static void share(const double *perim, size_t nr, size_t count, double spacing, size_t *cnt)
{
    double total = 0;
    for (size_t k = 0; k < nr; k++) total += perim[k];
    size_t used = 0;
    for (size_t k = 0; k < nr; k++) {
        double want = spacing > 0 ? round(perim[k] / spacing) : floor((double)count * perim[k] / total);
        cnt[k] = want < MP_MIN_RING_SAMPLES ? MP_MIN_RING_SAMPLES : (size_t)want;
        used += cnt[k];
    }
    while (spacing <= 0 && used < count) { /* hand out the rest */
        size_t best = 0;
        double gap = -1;
        for (size_t k = 0; k < nr; k++) {
            double g = (double)count * perim[k] / total - (double)cnt[k];
            if (g > gap) gap = g, best = k;
        }
        cnt[best]++;
        used++;
    }
}

int mp__samples_build(const mp__layer *l, size_t count, double spacing, mp__samples **out,
                      mp_error *err)
{
    *out = NULL;
    mp__samples *s = calloc(1, sizeof *s);
    size_t *cnt = calloc(l->nrings, sizeof *cnt);
    if (!s || !cnt) goto nomem;
    s->nrings = l->nrings;
    s->perim = calloc(l->nrings, sizeof *s->perim);
    s->ring_off = calloc(l->nrings + 1, sizeof *s->ring_off);
    if (!s->perim || !s->ring_off) goto nomem;
    double total = 0;
    for (size_t k = 0; k < l->nrings; k++) {
        size_t a = l->ring_off[k], b = l->ring_off[k + 1];
        for (size_t i = a; i < b; i++) s->perim[k] += dist(l->pts[i], l->pts[i + 1 < b ? i + 1 : a]);
        total += s->perim[k];
    }
    if (spacing > 0 && total / spacing > MP_MAX_SAMPLES) {
        free(cnt);
        mp__samples_free(s);
        return mp__seterr(err, MP_ETOOLARGE, "spacing %g mm gives %.0f samples; the limit is %d", spacing,
                          total / spacing, MP_MAX_SAMPLES);
    }
    share(s->perim, l->nrings, count, spacing, cnt);
    for (size_t k = 0; k < l->nrings; k++) s->ring_off[k + 1] = s->ring_off[k] + cnt[k];
    s->n = s->ring_off[l->nrings];
    if (s->n > MP_MAX_SAMPLES) {
        size_t n = s->n;
        free(cnt);
        mp__samples_free(s);
        return mp__seterr(err, MP_ETOOLARGE, "%zu samples (at least %d per ring); the limit is %d", n,
                          MP_MIN_RING_SAMPLES, MP_MAX_SAMPLES);
    }
    s->pts = malloc(sizeof *s->pts * s->n);
    s->s = malloc(sizeof *s->s * s->n);
    s->ring = malloc(sizeof *s->ring * s->n);
    s->edge = malloc(sizeof *s->edge * s->n);
    if (!s->pts || !s->s || !s->ring || !s->edge) goto nomem;
    for (size_t k = 0; k < l->nrings; k++) {
        size_t a = l->ring_off[k], b = l->ring_off[k + 1], i = a, m = cnt[k];
        double step = s->perim[k] / (double)m, at = 0; /* arc length at vertex i */
        for (size_t j = 0; j < m; j++) {
            double want = step * (double)j;
            mp_pt p = l->pts[i], q = l->pts[i + 1 < b ? i + 1 : a];
            double len = dist(p, q);
            while (at + len < want && i + 1 < b) {
                at += len;
                i++;
                p = q;
                q = l->pts[i + 1 < b ? i + 1 : a];
                len = dist(p, q);
            }
            double t = len > 0 ? (want - at) / len : 0;
            t = t < 0 ? 0 : t > 1 ? 1 : t;
            size_t o = s->ring_off[k] + j;
            s->pts[o] = (mp_pt){p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)};
            if (t == 0) s->pts[o] = p; /* exactly on the vertex */
            s->s[o] = want;
            s->ring[o] = k;
            s->edge[o] = i;
        }
    }
    s->spacing = total / (double)s->n;
    free(cnt);
    *out = s;
    return MP_OK;
nomem:
    free(cnt);
    mp__samples_free(s);
    return mp__seterr(err, MP_ENOMEM, "out of memory sampling the boundary");
}
