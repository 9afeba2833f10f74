/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * svg.h - an SVG picture of a partitioned layer (proto svg).
 *
 * Shows what a user checks first: the cells (one colour each, with their
 * area and share), the layer boundary, the MAT coloured by radius (blue =
 * thin, red = thick; needs r->graph), the selected disks and the robot
 * sites with their numbers.
 */
#ifndef MP_PROTO_SVG_H
#define MP_PROTO_SVG_H

#include <stdio.h>

#include "medialpart.h"

/* Writes the picture to f.  Returns 0, or -1 on a write error. */
int mp_proto_svg_write(FILE *f, const mp_layer_in *layer, const mp_result *r);

#endif
