/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * plan.h - a whole part planned (plan): the one stage that every front
 * end runs - `medialpart part` in-process and over a farm of daemons, the
 * daemon's part jobs (TCP partition_mesh, POST /v1/parts) and so the page
 * - so that the same layers and parameters give the same plan, byte for
 * byte (timings and paths aside), whatever ran its layers.
 *
 * The stage.  From a part's layers (sections already cut: the front end
 * slices, with the core's mesh.h), the plan
 *  1. counts each layer's robots: the geometry's N (mp_count, no
 *     placement);
 *  2. partitions every layer (pass 1) for at most the largest team under
 *     consideration: min(the largest N, 2 x the median N, max_robots,
 *     20 - the most the team rule can ever recommend), or the team when
 *     one is given;
 *  3. sizes the team from those plans (proto/team.h: the makespan curve
 *     and its knee; a layer may take more robots than its N, up to its
 *     area over robot.min_cell, when the team has them idle) and gives
 *     every layer its count, smoothed along z;
 *  4. partitions again (pass 2) the layers whose count changed, keeping
 *     the pass-1 answer where more robots would not print sooner;
 *  5. numbers the robots along z (mp_result_follow_team).
 * Layers go in runs: consecutive layers, at least MP_PLAN_RUN long, that
 * end only where the section changes (a prism is one run); each layer of
 * a run is warm-started from the one below, so robots keep their cells
 * wherever the section does not change.  Runs go in parallel; nothing
 * depends on how many threads or daemons ran them.
 *
 * No I/O and no threads here.  The plan hands out batches of independent
 * tasks (mp_plan_next); an executor runs each with mp_plan_task_run, or
 * ships a partition elsewhere (a daemon: the task's layer, its params and
 * the warm start's sites on the wire; the result's JSON text back through
 * mp_plan_task_result), then calls mp_plan_step.  Every result is kept as
 * its JSON text (proto/result.h, 12 digits) and planned on as read back
 * from it, so what is planned on is the same whoever computed it.
 *
 * Ownership: mp_plan_create copies the rows and borrows their sections
 * (in) until mp_plan_free.  Tasks belong to the plan; between
 * mp_plan_next and mp_plan_step each task may be written by one thread.
 * The accessors' pointers live until mp_plan_free.
 */
#ifndef MP_PLAN_H
#define MP_PLAN_H

#include <jansson.h>
#include <stddef.h>

#include "medialpart.h"

#define MP_PLAN_RUN 16 /* layers of a run at least (a run ends only where the section changes) */

/* One layer as the front end has it. */
typedef struct mp_plan_layer {
    const mp_layer_in *in;    /* its section (borrowed); NULL when decided */
    double z, area;           /* mm, mm^2 */
    int has_z;
    size_t regions, holes;
    int code;                 /* decided before planning: MP_OK with no section = empty */
    char msg[256];
    int empty;                /* the plane misses the part */
    size_t gaps_closed, open_dropped; /* repaired as slicers repair (mesh.h) */
    int united;
    double area_before;
} mp_plan_layer;

typedef struct mp_plan_options {
    mp_params params;         /* bases borrowed */
    int team;                 /* > 0 the team; 0 the recommended one; < 0 none (each layer its own N) */
    int coherent;             /* runs and robot ids along z; 0: every layer alone */
    int gcode;                /* 1: every robot's program too (GCODE tasks, after the ids) */
    int robot_frame;          /* ... in each robot's frame (its base at 0, 0) */
    size_t max_gcode_bytes;   /* ... at most this much text for the part (0: no limit) */
} mp_plan_options;

typedef enum mp_plan_kind {
    MP_PLAN_COUNT,            /* the geometry's N of a layer */
    MP_PLAN_PARTITION,        /* a layer partitioned */
    MP_PLAN_FOLLOW,           /* the ids along z, every layer (one task) */
    MP_PLAN_GCODE             /* a layer's program for every robot of the team */
} mp_plan_kind;

typedef struct mp_plan mp_plan;

typedef struct mp_plan_task {
    mp_plan_kind kind;
    size_t layer;
    const mp_layer_in *in;    /* COUNT, PARTITION */
    mp_params params;         /* ... as the plan sets them */
    const mp_result *warm;    /* PARTITION: the layer below's result (its sites), or NULL */
    mp_plan *plan;            /* FOLLOW */
    int team;                 /* PARTITION weighing a team size (its bases in params), 0 otherwise */
    /* the outcome, set by whoever ran it */
    int code;
    char msg[512];
    int robots;               /* COUNT */
    char *text;               /* PARTITION: the result JSON (owned) */
    mp_result *r;             /* ... read back from it */
    char **gcode;             /* GCODE: the team's programs of the layer (owned) */
} mp_plan_task;

struct mp_proto_request;
/* The rows of a sliced mesh request (proto/slice.h: its part's rows, its
 * layers the sections, borrowed), malloc'ed; NULL when memory runs out. */
mp_plan_layer *mp_plan_part_layers(const struct mp_proto_request *r);

/* A plan of n layers; NULL with err when memory runs out or the options
 * are wrong (MP_EPARAM). */
mp_plan *mp_plan_create(const mp_plan_layer *layers, size_t n, const mp_plan_options *o, mp_error *err);
void mp_plan_free(mp_plan *p);

/* The next batch of independent tasks (*n of them), or NULL when the plan
 * is made. */
mp_plan_task *mp_plan_next(mp_plan *p, size_t *n);
/* Runs t here (any thread): ctx's cancel, deadline and max_work apply.
 * Returns t->code. */
int mp_plan_task_run(mp_plan_task *t, const mp_ctx *ctx);
/* A partition's outcome computed elsewhere: its result's JSON text
 * (taken), read back.  Returns t->code. */
int mp_plan_task_result(mp_plan_task *t, char *text);
/* After every task of the batch has its outcome: the plan goes on. */
void mp_plan_step(mp_plan *p);

/* Where the plan is, for progress lines: the pass (1 .. passes; 0 while
 * counting) and the tasks of it done and planned. */
void mp_plan_where(const mp_plan *p, int *pass, int *passes, size_t *done, size_t *total);

/* A runner of batches: returns 0, or nonzero to stop the plan (the
 * executor failed as a whole, e.g. no daemon could be reached). */
typedef int (*mp_plan_exec_fn)(void *user, mp_plan *p, mp_plan_task *tasks, size_t n);
/* Runs the plan to its end through exec; 0, or exec's nonzero. */
int mp_plan_run(mp_plan *p, mp_plan_exec_fn exec, void *user);

/* The plan, once made. */
/* MP_OK, or MP_ENOMEM when memory ran out where the plan itself is made
 * (its runs, the team, the ids along z), or the code of a team size's
 * weighing that failed for another reason than reach (busy, the solver):
 * then it is not the plan and no front end may give it as one (*msg says
 * why).  Canceled and past the deadline end the layers as rows do.  A layer whose own partition failed has that
 * as its outcome. */
int mp_plan_status(const mp_plan *p, const char **msg);
size_t mp_plan_count(const mp_plan *p);
/* Layer k's outcome: MP_OK with a result (or empty), or an error code and
 * its message. */
int mp_plan_outcome(const mp_plan *p, size_t k, const char **msg);
const mp_result *mp_plan_result(const mp_plan *p, size_t k);      /* NULL when none */
const mp_layer_in *mp_plan_section(const mp_plan *p, size_t k);   /* its section, NULL when none */
const char *mp_plan_result_text(const mp_plan *p, size_t k);      /* its JSON text, NULL when none */
int mp_plan_team(const mp_plan *p);                               /* the team planned for */
/* The plan line every front end prints ("team: 6 robots (recommended) ...",
 * or "no plan: ..."), into buf (n bytes). */
void mp_plan_line(const mp_plan *p, char *buf, size_t n);
/* The programs (options.gcode), once the plan is made.  The status:
 * MP_OK; or, when there are none, why: a layer failed (its code: no
 * program skips a layer), the text passed max_gcode_bytes (MP_ETOOLARGE),
 * memory ran out, or the plan was canceled or ran past its deadline. */
int mp_plan_gcode_status(const mp_plan *p, const char **msg);
/* The team whose programs these are (ids 0 .. n - 1), and robot id's
 * head (mp_gcode_header: where it stands, the process; NULL when there
 * are no programs). */
size_t mp_plan_gcode_team(const mp_plan *p);
const char *mp_plan_gcode_head(const mp_plan *p, size_t robot);
/* Robot id's program for layer k (NULL: the layer has no section, or no
 * programs).  A robot's file is its head, then its layers in order. */
const char *mp_plan_gcode(const mp_plan *p, size_t k, size_t robot);

/* The robots' cells as solids (mp_solids) in a 3MF package (proto
 * threemf.h, an object "robot K" per robot): layer k's cells extruded
 * over its slab, from halfway to the layer below to halfway to the one
 * above (the first and last as thick as their neighbour's gap; a lone
 * layer robot.height), so the objects stack into the part.  Into *out
 * (malloc'd, *len bytes): MP_OK, MP_ENOMEM, MP_EGEOM or MP_EINTERNAL. */
int mp_plan_3mf(const mp_plan *p, unsigned char **out, size_t *len, mp_error *err);

/* The figures of part.svg's team panel. */
typedef struct mp_plan_figures {
    int team, recommended, most; /* the team, the rule's, the curve's length */
    const char *source;       /* "recommended", "--team", "bases", ... */
    const double *curve;      /* makespan s for 1 .. most robots (modelled from the plans) */
    double makespan_s, utilisation;
    size_t failed, planned;   /* layers that failed, layers with robots */
    size_t sampled;           /* > 0: the curve is each team size planned, schedules and all, on this many
                                 layers and scaled to the part; 0: modelled from pass 1's plans */
} mp_plan_figures;
void mp_plan_figures_of(const mp_plan *p, mp_plan_figures *f);

/* The summary (new reference; NULL when memory runs out): the layers'
 * rows, robots, team, makespan, utilisation, carried; what each front end
 * adds (its source, placement, timings, files) it adds itself. */
json_t *mp_plan_summary(const mp_plan *p);

/* Text of a section as a layer request's GeoJSON ({"geometry":
 * MultiPolygon, "z"}), every coordinate to 17 digits (the same doubles
 * read back); malloc'ed, NULL when memory runs out. */
char *mp_plan_layer_json(const mp_layer_in *in);

#endif
