/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * disks.h - exact area arithmetic on unions of disks.
 *
 * mp__disk_gain() is the selection gain f(v) = |A(v)| - |A(v) ∩ ∪ A(u)|:
 * the area of one disk not covered by a set of disks, by integrating
 * x dy - y dx over the circular arcs that bound the uncovered region
 * (Green's theorem).  No raster, no polygonised circle: the result is exact
 * up to floating-point rounding.
 */
#ifndef MP_DISKS_H
#define MP_DISKS_H

#include <stddef.h>

typedef struct mp__disk {
    double x, y, r; /* centre and radius, mm */
} mp__disk;

/* Disks one gain can be taken against, at most (the robot limit is 256,
 * one disk or more each); the work buffers live on the stack (~25 KiB). */
#define MP_DISKS_MAX 256

/* Area of d not covered by the union of u[0..n), mm^2, in [0, pi r^2].
 * Identical disks in u count once.  n <= MP_DISKS_MAX (NaN beyond: a
 * programming error, never an area). */
double mp__disk_gain(mp__disk d, const mp__disk *u, size_t n);

/* Area of the union of u[0..n), mm^2 (sum of successive gains); n <=
 * MP_DISKS_MAX + 1. */
double mp__disk_union_area(const mp__disk *u, size_t n);

#endif
