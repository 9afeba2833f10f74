/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * team.h - the team of robots for a whole part (proto team): the makespan
 * curve, the recommended team size and the active robots per layer.  Pure
 * arithmetic on the layers' figures: the planner (plan/plan.h) sizes a
 * part's team with it, on every front end.
 *
 * The curve.  Each layer k was first partitioned (pass 1) for N_k robots
 * (the geometry's, capped at the largest team under consideration, plus
 * any added for reach), which gives its robots' summed print time U_k and
 * its efficiency e_k = U_k / (N_k x its slowest robot's time).  A layer
 * can take T_k >= N_k robots (its area over robot.min_cell: robots idle
 * in a larger team print it sooner).  A team of M robots prints layer k
 * with a = min(T_k, M) of them in U_k / (a e_k) (the layer's work spread
 * evenly at the efficiency it had), plus the robot model's wait between
 * layers; makespan(M) is the sum over the layers.  The planned team's
 * makespan is then measured on the layers as planned (pass 2), not
 * modelled.
 *
 * The rule.  The recommended team is the smallest M from which one more
 * robot never saves MP_PROTO_TEAM_KNEE (5 %) of the part's time or more: the knee
 * of the curve.
 *
 * Active robots.  Layer k wants min(T_k, team) (l->robots is T_k).  Bottom to top, the
 * count changes from the layer below's only where the topology (regions,
 * holes) changes, or where the change holds: the next MP_PROTO_TEAM_HOLD (3)
 * layers all want to go the same way (the count then goes to the nearest
 * of what they want).  So robots are not added and removed for one or
 * two layers: no blip (a[k-1] == a[k+1] != a[k]) is left where the
 * topology does not change.
 */
#ifndef MP_PROTO_TEAM_H
#define MP_PROTO_TEAM_H

#include <stddef.h>

#define MP_PROTO_TEAM_KNEE 0.05
#define MP_PROTO_TEAM_RULE "the smallest team from which one more robot never saves 5 % of the part's time " \
                           "(the curve: each layer's pass-1 work spread over the robots it can take)"
#define MP_PROTO_TEAM_HOLD 3

/* One layer as the team plan sees it. */
typedef struct mp_proto_team_layer {
    int robots;       /* N_k: 0 = no robots (empty, or an error) */
    double work_s;    /* U_k, s */
    double eff;       /* e_k in (0, 1] */
    size_t regions, holes;
} mp_proto_team_layer;

/* makespan_s[m - 1] for m = 1 .. most: the modelled curve (each team's
 * own active counts).  0, or -1 when memory runs out. */
int mp_proto_team_curve(const mp_proto_team_layer *l, size_t n, double wait, int most, double *makespan_s);
/* The recommended team on curve[0 .. most - 1] (MP_PROTO_TEAM_KNEE). */
int mp_proto_team_recommend(const double *curve, int most);
/* active[k] for a team of `team`; returns the blips smoothed. */
size_t mp_proto_team_active(const mp_proto_team_layer *l, size_t n, int team, int *active);
/* Blips left in a count sequence (a[k-1] == a[k+1] != a[k], all > 0)
 * where the topology does not change. */
size_t mp_proto_team_blips(const mp_proto_team_layer *l, const int *a, size_t n);

#endif
