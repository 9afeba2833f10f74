/*
 * team.c - the makespan curve, the recommended team, active robots
 * (team.h).
 */
#include "team.h"

#include <stdlib.h>

static int same_topology(const team_layer *p, const team_layer *q)
{
    return p->parts == q->parts && p->holes == q->holes;
}

static double layer_time(const team_layer *l, int a)
{
    return l->work_s / ((double)a * (l->eff > 0 ? l->eff : 1));
}

int team_curve(const team_layer *l, size_t n, double wait, int most, double *makespan_s)
{
    int *a = malloc(sizeof *a * (n ? n : 1));
    if (!a) return -1;
    for (int m = 1; m <= most; m++) {
        double t = 0;
        team_active(l, n, m, a);
        for (size_t k = 0; k < n; k++)
            if (l[k].robots > 0) t += layer_time(&l[k], a[k]) + wait;
        makespan_s[m - 1] = t;
    }
    free(a);
    return 0;
}

int team_recommend(const double *curve, int most)
{
    int rec = 1;
    for (int m = 1; m < most; m++)
        if (curve[m - 1] - curve[m] >= TEAM_KNEE * curve[m - 1]) rec = m + 1;
    return rec;
}

size_t team_blips(const team_layer *l, const int *a, size_t n)
{
    size_t b = 0;
    for (size_t k = 1; k + 1 < n; k++)
        b += a[k - 1] > 0 && a[k] > 0 && a[k - 1] == a[k + 1] && a[k] != a[k - 1] && same_topology(&l[k - 1], &l[k]) &&
             same_topology(&l[k], &l[k + 1]);
    return b;
}

size_t team_active(const team_layer *l, size_t n, int team, int *active)
{
    size_t smoothed = 0;
    for (size_t k = 0; k < n; k++) {
        int want = l[k].robots < team ? l[k].robots : team, was = k ? active[k - 1] : 0;
        int band = (int)(TEAM_BAND * was) > 1 ? (int)(TEAM_BAND * was) : 1;
        int keep = want > 0 && was > 0 && same_topology(&l[k - 1], &l[k]) && abs(want - was) <= band;
        active[k] = keep ? was : want;
        smoothed += keep && want != was;
    }
    for (size_t k = 1; k + 1 < n; k++) {
        int same = same_topology(&l[k - 1], &l[k]) && same_topology(&l[k], &l[k + 1]);
        if (same && active[k] > 0 && active[k - 1] > 0 && active[k - 1] == active[k + 1] && active[k] != active[k - 1])
            active[k] = active[k - 1], smoothed++;
    }
    return smoothed;
}
