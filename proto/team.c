/*
 * team.c - the makespan curve, the recommended team, active robots
 * (team.h).
 */
#include "team.h"

#include <stdlib.h>

static int same_topology(const mp_proto_team_layer *p, const mp_proto_team_layer *q)
{
    return p->regions == q->regions && p->holes == q->holes;
}

static double layer_time(const mp_proto_team_layer *l, int a)
{
    return l->work_s / ((double)a * (l->eff > 0 ? l->eff : 1));
}

int mp_proto_team_curve(const mp_proto_team_layer *l, size_t n, double wait, int most, double *makespan_s)
{
    int *a = malloc(sizeof *a * (n ? n : 1));
    if (!a) return -1;
    for (int m = 1; m <= most; m++) {
        double t = 0;
        mp_proto_team_active(l, n, m, a);
        for (size_t k = 0; k < n; k++)
            if (l[k].robots > 0) t += layer_time(&l[k], a[k]) + wait;
        makespan_s[m - 1] = t;
    }
    free(a);
    return 0;
}

int mp_proto_team_recommend(const double *curve, int most)
{
    int rec = 1;
    for (int m = 1; m < most; m++)
        if (curve[m - 1] - curve[m] >= MP_PROTO_TEAM_KNEE * curve[m - 1]) rec = m + 1;
    return rec;
}

size_t mp_proto_team_blips(const mp_proto_team_layer *l, const int *a, size_t n)
{
    size_t b = 0;
    for (size_t k = 1; k + 1 < n; k++)
        b += a[k - 1] > 0 && a[k] > 0 && a[k - 1] == a[k + 1] && a[k] != a[k - 1] && same_topology(&l[k - 1], &l[k]) &&
             same_topology(&l[k], &l[k + 1]);
    return b;
}

static int wants(const mp_proto_team_layer *l, int team)
{
    return l->robots < team ? l->robots : team;
}

size_t mp_proto_team_active(const mp_proto_team_layer *l, size_t n, int team, int *active)
{
    size_t smoothed = 0;
    for (size_t k = 0; k < n; k++) {
        int want = wants(&l[k], team), was = k ? active[k - 1] : 0;
        if (want == 0 || was == 0 || want == was || !same_topology(&l[k - 1], &l[k])) {
            active[k] = want;
            continue;
        }
        /* a change holds when the next MP_PROTO_TEAM_HOLD layers (same topology) all
         * want to go the same way: to the nearest of what they want */
        int up = want > was, to = want;
        size_t h = 1;
        for (; h < MP_PROTO_TEAM_HOLD && k + h < n && same_topology(&l[k + h - 1], &l[k + h]); h++) {
            int w = wants(&l[k + h], team);
            if (w == 0 || (up ? w <= was : w >= was)) break;
            to = up ? (w < to ? w : to) : (w > to ? w : to);
        }
        int holds = h == MP_PROTO_TEAM_HOLD || k + h == n || !same_topology(&l[k + h - 1], &l[k + h]);
        active[k] = holds ? to : was;
        smoothed += active[k] != want;
    }
    return smoothed;
}
