/*
 * robot.c - a cell's reach, toolpath and print time (robot.h).
 */
#include "robot.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"
#include "toolpath.h"
#include "validate.h"

/* What a move of L mm at v mm/s takes over L / v when it speeds up from
 * and slows down to the jerk speed at rb->accel (a trapezoid, or a
 * triangle when too short to reach v). */
static double accel_extra(const mp_robot *rb, double L, double v)
{
    double a = rb->accel, v0 = fmin(MP_ROBOT_JERK, v);
    if (a <= 0 || L <= 0) return 0;
    double d = (v * v - v0 * v0) / (2 * a);
    double t = L >= 2 * d ? (L - 2 * d) / v + 2 * (v - v0) / a : 2 * (sqrt(v0 * v0 + a * L) - v0) / a;
    return t - L / v;
}

/* The time acceleration adds to t's moves: each travel a move, printed
 * moves one run until a corner sharper than MP_ROBOT_CORNER or a travel. */
static double accel_of(const mp_robot *rb, const mp__toolpath *t)
{
    double extra = 0, run = 0;
    for (size_t i = 1; i < t->n; i++) {
        mp_pt p = t->m[i - 1].to, q = t->m[i].to;
        double l = mp__len(q.x - p.x, q.y - p.y);
        if (!t->m[i].print) {
            extra += accel_extra(rb, run, rb->speed) + accel_extra(rb, l, rb->travel), run = 0;
            continue;
        }
        run += l;
        int last = i + 1 == t->n || !t->m[i + 1].print;
        mp_pt r = last ? q : t->m[i + 1].to;
        double m = mp__len(r.x - q.x, r.y - q.y);
        if (last || (l > 0 && m > 0 && ((q.x - p.x) * (r.x - q.x) + (q.y - p.y) * (r.y - q.y)) / (l * m) < MP_ROBOT_CORNER))
            extra += accel_extra(rb, run, rb->speed), run = 0;
    }
    return extra;
}

static double far_from(const mp_cell_poly *poly, mp_pt o)
{
    double d = 0;
    for (size_t r = 0; r < poly->nrings; r++)
        for (size_t i = 0; i < poly->rings[r].n; i++)
            d = fmax(d, mp__len(poly->rings[r].pts[i].x - o.x, poly->rings[r].pts[i].y - o.y));
    return d;
}

int mp__robot_cell(const mp_robot *rb, mp_cell *c, mp_error *err)
{
    c->reach_mm = 0;
    for (size_t p = 0; p < c->npolys; p++) c->reach_mm = fmax(c->reach_mm, far_from(&c->polys[p], c->from));
    for (size_t i = 0; i < c->nislands; i++) c->reach_mm = fmax(c->reach_mm, far_from(&c->islands[i].poly, c->from));
    mp__toolpath_cell *tc;
    mp__toolpath t = {0};
    int rc = mp__toolpath_cell_create(rb, c, 0, NULL, &tc, err);
    if (rc == MP_OK) rc = mp__toolpath_whole(tc, &t, err);
    c->toolpath_mm = t.print_mm;
    c->travel_mm = t.travel_mm;
    c->time_s = t.print_mm / rb->speed + t.travel_mm / rb->travel + accel_of(rb, &t);
    mp__toolpath_cell_free(tc);
    mp__toolpath_free(&t);
    return rc;
}
