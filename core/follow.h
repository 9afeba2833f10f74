/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * follow.h - robots that keep their place from one layer to the next
 * (core follow; the public entry is mp_result_follow in medialpart.h).
 *
 * Two results' cells are overlaid by a scanline: MP_FOLLOW_ROWS horizontal
 * lines across the layer, each cut exactly by every cell ring (even-odd
 * rule, islands included), the spans of the two layers merged; a row's
 * overlap counts for the row's height (midpoint rule).  Robots are then
 * matched greedily, the largest overlap first (ties: lower previous id,
 * then lower current index).
 */
#ifndef MP_FOLLOW_H
#define MP_FOLLOW_H

#include "medialpart.h"

#define MP_FOLLOW_ROWS 512

/* overlap[i * cur->robots + j]: area (mm^2) of prev's robot i (cell and
 * islands) within cur's robot j.  Returns 0, or -1 when out of memory. */
int mp__follow_overlap(const mp_result *prev, const mp_result *cur, double *overlap);

/* r's sites and cells in ascending cells[].robot (ids given).  0, or -1
 * when memory runs out (r unchanged). */
int mp__result_order(mp_result *r);

#endif
