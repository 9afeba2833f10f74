/*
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
    double layer_height, first_z; /* part: slicing a mesh (0 = default) */
    int has_first_z, axis, jobs;
    int coherent;    /* part: robots keep their place from layer to layer (default 1) */
    const char *zs;  /* part: explicit heights "z1,z2,..." */
    const void *mesh; size_t mesh_len; /* part --server: the mesh to send */
    const char *slicing; /* part --server: the slicing members, JSON text */
    int team;        /* part --team N: plan for N robots (0 = the recommended team) */
    const char *units;   /* part: the mesh's units ("mm" default) */
    mp_mesh_placement place; /* part: units, --scale, --rotate*, --center */
    double box[6];   /* part: the (last) mesh's box after placement, mm */
    int placed;      /* a mesh was placed (summary.json "placement") */
    double file_mm;  /* ... and the unit its file declares */
    char size_warning[200];
    mp_pt bases[MP_MAX_ROBOTS]; /* --bases FILE (p.bases points here) */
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
/* Warns on stderr when alpha is within CLI_STEP_WARN of a step of the
 * robot count; with --alpha-curve prints the curve on stdout. */
void cli_curve(const cli *c, const mp_result *r);
#define CLI_STEP_WARN 0.01
/* The progress callback of an in-process partition: the bar on stderr. */
void cli_progress(void *user, const mp_progress *p);
/* Edit distance of two short strings ("did you mean"). */
size_t cli_distance(const char *a, const char *b);
void cli_bar_robots(int robots);
void cli_bar(int generation, int generations, double best);

/* One layer as the daemon answered it: result JSON text (owned), or an
 * error, or empty; where it is (meshes). */
typedef struct cli_remote_out {
    char *result;
    char code[64];
    char message[512];
    double z, area;
    size_t regions;
    int empty;
} cli_remote_out;

/* The layers' results from c->server (*out: n entries, caller frees them
 * and their results); 0, or 1 when the daemon could not be reached. */
int cli_remote_layers(cli *c, const char *const *layers, size_t n, cli_remote_out **out);
/* The same for c->mesh, cut by the daemon as c->slicing says; *n layers. */
int cli_remote_mesh(cli *c, cli_remote_out **out, size_t *n);

/* A mesh's layers over a farm (part --server LB:PORT): runs of layers,
 * each a partition_mesh of its own (slicing[k]: the members with its
 * explicit heights; its layers from first[k]), on --jobs connections at
 * once (CLI_FARM_JOBS by default), through the load balancer to any of
 * its daemons; a dropped connection's runs are resubmitted.  *out gets
 * the layers in order (the caller frees them).  0, or 1 (a run failed:
 * said on stderr). */
#define CLI_FARM_JOBS 4
int cli_remote_mesh_runs(cli *c, const char *const *slicing, const size_t *first, size_t runs, size_t layers,
                         cli_remote_out **out);

/* partition --server, and part. */
int cli_remote_partition(cli *c);
int cli_part(int argc, char **argv);
/* part (part.c): the layers of files[0..n) - meshes are sliced -
 * partitioned on c->jobs threads, or by c->server; results, summary.json,
 * part.svg, the table. */
int cli_part_local(cli *c, char **files, size_t n);

#endif
