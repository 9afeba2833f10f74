/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * cli.h - what the files of the medialpart command share: the options
 * (options.c), file reading, atomic output and the progress bar
 * (output.c), the daemon-backed commands (remote.c) and whole parts
 * (part.c); main.c holds main and partition.
 */
#ifndef MP_CLI_H
#define MP_CLI_H

#include <stddef.h>
#include <stdio.h>

#include "medialpart.h"
#include "mesh.h"
#include "members.h"
#include "plan.h"

#define CLI_SERVER_TIMEOUT_S 120 /* s: 20 times the longest layer at the default cost limit */

typedef struct cli {
    const char *input, *output, *svg, *geojson;
    const char *const *inputs; /* all positional arguments (part) */
    size_t ninputs;
    const char *server, *token;
    double server_timeout_s; /* --server-timeout: a daemon silent this long is taken for hung (CLI_SERVER_TIMEOUT_S) */
    int quiet;
    int alpha_curve; /* print N(alpha) as a table (the JSON only with -o) */
    double max_work; /* cost model limit (in-process only); 0 = default */
    int jobs;
    int coherent;    /* part: robots keep their place from layer to layer (default 1) */
    const char *zs;  /* part: explicit heights "z1,z2,..." */
    mp_proto_members m; /* part: a part's members (--team, --units, --scale, --center, --layer-height, --first-z,
                           --axis) as its table has them (proto/members.h), set by the table's options */
    double rotate[3]; /* part: --rotate-x, --rotate-y, --rotate (degrees) */
    mp_mesh_placement place; /* part: the placement the members say, as the daemon reads it (part.c) */
    char units[16];  /* ... its units' name ("" = the file's) */
    json_t *placement; /* part: the (last) mesh's placement for summary.json (the daemon's writer; owned) */
    mp_pt bases[MP_MAX_ROBOTS]; /* --bases FILE (p.bases points here) */
    const char *gcode, *gcode_start, *gcode_end; /* --gcode DIR, its templates */
    const char *csv;       /* part --csv FILE */
    const char *solids;    /* part --3mf FILE: the cells as solids, an object per robot */
    int gcode_robot_frame; /* --gcode-frame robot */
    mp_params p;
} cli;

/* Prints the help text (the parameters' from MP_PARAMS). */
void cli_print_usage(FILE *f);
/* Prints MP_PARAMS as a Markdown table (medialpart --parameters). */
void cli_print_parameters(FILE *f);
/* Prints the error codes as a Markdown table (medialpart --errors). */
void cli_print_errors(FILE *f);

/* Parses options after the command word; many = several inputs allowed.
 * Returns 0 or the exit status. */
int cli_parse(int argc, char **argv, cli *c, int many);
/* Prints "medialpart: CODE: message" and returns the exit status (2 for
 * bad input, 1 for internal errors). */
int cli_fail(int code, const char *fmt, const char *arg);
/* Reads a whole file ("-" = stdin), at most 64 MiB, NUL-terminated (caller
 * frees); NULL with *code/why. */
char *cli_slurp(const char *path, size_t *len, int *code, char *why, size_t whylen);
/* A layer's name from its file: the base name without its last 5
 * characters (".json"), into name (n bytes). */
void cli_layer_name(const char *file, char *name, size_t n);
/* Writes r as a GeoJSON FeatureCollection to path; 0 or the exit status. */
int cli_write_geojson(const char *path, const mp_result *r);
/* Writes text (or, text NULL, the SVG of r) to path via a temporary file. */
int cli_write_atomic(const char *path, const mp_layer_in *layer, const mp_result *r, const char *text);
/* len bytes of data as path, atomically (path.tmpPID renamed): 0 or -1. */
int cli_write_bytes(const char *path, const void *data, size_t len);
/* Warns on stderr when alpha is within CLI_STEP_WARN of a step of the
 * robot count; with --alpha-curve prints the curve on stdout. */
void cli_curve(const cli *c, const mp_result *r);
#define CLI_STEP_WARN 0.01
/* The progress callback of an in-process partition: the bar on stderr. */
void cli_progress(void *user, const mp_progress *p);
void cli_bar_robots(int robots);
void cli_bar(int generation, int generations, double best);

/* The progress of a plan (progress.c): "pass 1/2: layer 37/536, ~40 s
 * left" on stderr, in place on a terminal, else a line every 10 s;
 * nothing with -q.  batch_done: tasks of the current batch done. */
typedef struct cli_plan_progress cli_plan_progress;
/* (progress.c) NULL when memory runs out (then no progress is shown);
 * free says the last line's end. */
cli_plan_progress *cli_plan_progress_new(const cli *c);
void cli_plan_progress_free(cli_plan_progress *g);
void cli_plan_tick(cli_plan_progress *g, const mp_plan *p, size_t batch_done);

/* part --server HOST:PORT: the plan's partitions run by a farm of daemons
 * (one, or many behind a load balancer), each a partition request of its
 * own with the task's warm start on the wire, on --jobs connections at
 * once (CLI_FARM_JOBS by default); counting and numbering run here.  An
 * mp_plan_exec_fn (user: a cli_farm): 0, or 1 when no daemon could be
 * reached (said on stderr). */
#define CLI_FARM_JOBS 4
#define CLI_FARM_MAX 256 /* connections at most */
typedef struct cli_farm_slot cli_farm_slot;
typedef struct cli_farm {
    const cli *c;
    cli_plan_progress *g;
    cli_farm_slot *slots; /* the connections, kept from batch to batch (cli_farm_close) */
} cli_farm;
int cli_farm_exec(void *user, mp_plan *p, mp_plan_task *t, size_t n);
/* Closes the farm's connections (saying on stderr which were resubmitted). */
void cli_farm_close(cli_farm *f);

/* --gcode DIR (gcode.c): DIR/robot_K.gcode per robot K, the core's
 * programs (the plan's for a part, mp_gcode_team's for a layer) with
 * --gcode-start after each head and --gcode-end last.  Each returns 0 or
 * the exit status (said on stderr). */
/* part (part 1): a print's layers are its beads (--layer-height sets
 * robot.height when a line can print it and robot.height is the
 * default's; with --gcode and no layers asked, the layers follow
 * robot.height); then, with --gcode, a layer the line cannot print is
 * refused.  0 or the exit status. */
int cli_gcode_check(cli *c, int part);
/* The part's programs (the plan was made with options.gcode). */
int cli_gcode_part(const cli *c, const mp_plan *p);
/* One layer's, each robot standing at its cell's `from`, at height z. */
int cli_gcode_partition(const cli *c, const mp_result *r, double z);

/* --- part (part.c) and its files (partsvg.c, exports.c) --- */

/* One layer: a slice of a mesh, or a GeoJSON file. */
typedef struct cli_job {
    char name[64];
    const char *file;     /* GeoJSON source, or NULL for a slice */
    mp_slice slice;
    struct mp_proto_layer *pl; /* (proto/layer.h) */
    const mp_layer_in *layer;
    double z, area;
    int has_z;
    size_t regions, holes;
    int code;             /* the slicing's outcome */
    char msg[256];
    int picture;          /* drawn in part.svg */
} cli_job;

/* --geojson FILE: every layer's cells, sites and selected vertices in one
 * FeatureCollection, each feature with its layer's index and z. */
int cli_part_geojson(const char *path, const mp_plan *p, const cli_job *jobs, size_t n);
/* part.svg: robots and area along z, and a few layers. */
int cli_part_svg(const char *path, const mp_plan *p, cli_job *jobs, size_t n);
/* The pictures: four layers with polygons, evenly spaced. */
void cli_part_choose_pictures(cli_job *jobs, size_t n);
/* --csv FILE: a row per layer and robot; start_s and end_s from the
 * part's start (each layer after the one below and the cell's wait), the
 * robot's first task's start and last task's end in the layer's schedule;
 * time_s its print time. */
int cli_part_csv(const char *path, const mp_plan *p, const cli_job *jobs, size_t n);
/* --3mf FILE: the cells as solids (plan.h).  0 or the exit status. */
int cli_part_3mf(const char *path, const mp_plan *p);

/* partition --server (remote.c). */
int cli_remote_partition(cli *c);
/* part (part.c): the arguments' layer files and meshes (folders: their
 * *.json) planned on c->jobs threads, or by c->server's farm; results,
 * summary.json, part.svg and the files asked for.  The exit status. */
int cli_part(int argc, char **argv);

#endif
