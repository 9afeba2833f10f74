/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * faces_private.h - the layout of the faces object (faces.h), shared by
 * faces.c, which builds it, and grow.c, which grows cells over it; no
 * other file includes it.
 */
#ifndef MP_FACES_PRIVATE_H
#define MP_FACES_PRIVATE_H

#include "faces.h"
#include "borders.h"

/* An offer of a face to a cell in mp__faces_grow's heap. */
typedef struct hentry {
    double key;
    size_t face;
    int cell;
} hentry;

struct mp__faces {
    const mp__layer *l;
    const mp__bindex *bi;
    const mp__samples *s;
    size_t n;           /* faces */
    mp_pt *pt;          /* point of each face: samples, then added points */
    mp_pt *mid;         /* area centroid of each face: where distances are measured */
    double *area;       /* mm^2 */
    size_t *adj_off, *adj;
    double *adj_len;    /* length of the shared border, mm */
    mp__border *seg;           /* sorted by face */
    size_t nseg, *seg_off;
    hentry *heap;       /* scratch for growing: heap, best offers, labels, stack */
    size_t heap_cap;
    double *best;       /* by position in pface: nearest power distance */
    int64_t *lab;       /* by position in pface: nearest site (64 bits like bd, for the vector loop) */
    int *flab;          /* by face: the same */
    double *offer;      /* by face: best offer of the heap */
    size_t *stack, *comp, *keep;
    double *keep_area, *carea;
    size_t nregion;       /* regions (polygons of the layer) */
    size_t *pface;      /* faces region by region: those of region p are */
    size_t *pos;        /*   (face i is pface[pos[i]]) */
    size_t *poff;       /*   pface[poff[p] .. poff[p + 1]) */
    double *pmx, *pmy;  /* their centroids, in that order */
    double *pbox;       /* per region: bounding box of its samples and centroids */
    size_t *bucket, *bsite; /* nearest_grid's buckets and sites */
    size_t bucket_cap, bsite_cap;
};

#endif
