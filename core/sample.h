/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * sample.h - even sampling of the layer boundary by arc length.
 *
 * Every ring gets samples at equal arc-length steps from its first vertex;
 * the total count is shared among rings in proportion to their perimeter
 * (largest remainder), with at least MP_MIN_RING_SAMPLES per ring.  The
 * samples are the Voronoi generators of the MAT and the genes of the GA.
 */
#ifndef MP_SAMPLE_H
#define MP_SAMPLE_H

#include "validate.h"

#define MP_MIN_RING_SAMPLES 8

typedef struct mp__samples {
    mp_pt *pts;       /* n samples, ring after ring */
    double *s;        /* arc length of each sample from its ring's vertex 0, mm */
    size_t *ring;     /* ring of each sample */
    size_t *edge;     /* layer edge (index of its first point) of each sample */
    size_t n;
    size_t *ring_off; /* samples of ring k: ring_off[k] .. ring_off[k+1] */
    double *perim;    /* perimeter of each ring, mm */
    size_t nrings;
    double spacing;   /* mean spacing, mm */
} mp__samples;

/* Samples l with `count` samples in total, or with `spacing` mm between
 * samples when spacing > 0.  Returns MP_OK, MP_ETOOLARGE (over
 * MP_MAX_SAMPLES) or MP_ENOMEM, with err filled. */
int mp__samples_build(const mp__layer *l, size_t count, double spacing, mp__samples **out,
                      mp_error *err);
void mp__samples_free(mp__samples *s);

#endif
