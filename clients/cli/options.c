/*
 * options.c - the command line's words: the help text, the options of
 * partition and part (cli_parse, with "did you mean"), the robot model's
 * and the bases' arguments, and the one exit rule (cli_fail).
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <getopt.h>
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"
#include "codes.h"
#include "incident.h"
#include "jsonmem.h"
#include "layer.h"
#include "medialpart.h"
#include "mesh.h"
#include "request.h"
#include "result.h"
#include "svg.h"

/* The help text, in two parts (ISO C bounds one string literal at 4095). */
const char *const cli_usage[2] = {
    "usage: medialpart partition LAYER.json [options] [--server HOST:PORT]\n"
    "       medialpart part MODEL.stl|.obj|.off | LAYERS_DIR_OR_FILES... [-o OUTDIR] [--server HOST:PORT] [options]\n"
    "       medialpart --version | --help\n"
    "\n"
    "Splits one printing layer among robots from its medial axis (MedialPart).\n"
    "LAYER.json is a GeoJSON Polygon/MultiPolygon, a Feature, or {\"geometry\": ..., \"z\": ...};\n"
    "'-' reads standard input.  Coordinates in mm.\n"
    "\n"
    "options:\n"
    "  -o, --output FILE      write the result JSON to FILE (default: standard output)\n"
    "      --svg FILE         write a picture of the partition (part: the part's picture, instead of\n"
    "                         OUTDIR/part.svg)\n"
    "      --geojson FILE     write the cells, sites and selected vertices as a GeoJSON FeatureCollection\n"
    "                         (part: every layer's, each feature with its layer and z)\n"
    "      --alpha A          selection stops when f(v_k)/f(v_1) < A (default 0.2, range 0..1)\n"
    "      --max-robots M     never suggest more than M robots (default: no cap, limit 256)\n"
    "      --robots N         use N robots, skip the selection (robot-centric mode)\n"
    "      --samples K        boundary samples in total (default 1000, range 16..200000)\n"
    "      --spacing H        boundary sample spacing in mm (instead of --samples)\n"
    "      --population P     GA population (default 60, range 2..4096)\n"
    "      --generations G    GA generations at most (default 50, range 0..100000)\n"
    "      --stall S          stop the GA after S generations without gain (default 50)\n"
    "      --no-refine        skip the local search along the boundary after the GA\n"
    "      --prune-angle D    drop MAT ridges whose samples subtend < D degrees (default 10; 0 keeps all)\n"
    "      --seed S           random seed (default 1); same input + params + seed = same output\n"
    "      --select-on WHAT   'layer' (default) or 'hull': count robots on the convex hull (slender layers)\n"
    "      --balance MODE     'exact' (default: weights make the cells' areas equal), 'time' (then their print\n"
    "                         times, walls and islands included) or 'ga' (the GA's cells as they are)\n"
    "      --robot SPEC       the robot model: reach=R,line=W,speed=V,travel=T,walls=K[,infill=D][,wait=S]\n"
    "                         [,min_cell=A] (mm, mm/s, s, mm²; default reach=300,line=0.4,speed=40,\n"
    "                         travel=150,walls=2,infill=1,wait=2,min_cell=25; reach=0: unlimited). Cells get\n"
    "                         reach_mm, toolpath_mm, time_s; no cell extends past the reach (robots are\n"
    "                         added, or the layer is 'unreachable'); N is at most area / min_cell\n"
    "      --bases FILE       pin the robots: robot k stands at point k of FILE (JSON [[x, y], ...] or lines\n"
    "                         \"x y\"), its site is the boundary point nearest to it, it prints within reach\n"
    "      --min-part-area F  parts under this share of the layer are islands (default 0.01, range 0..1)\n"
    "      --max-work W       refuse (too_large) a layer whose placement needs more than W face\n"
    "                         evaluations (default 6e7, a few seconds; in-process only)\n"
    "      --alpha-curve      print the robot count for every alpha as a table (the JSON only with -o)\n"
    "      --mat              include the MAT graph in the result\n"
    "      --server HOST:PORT compute on a medialpartd instead of in-process (same output)\n"
    "      --token T          the daemon's auth token, if it has one\n"
    "  -q, --quiet            no progress bar\n"
    "\n"
    ,
    "part partitions every layer of a whole part: a mesh (STL binary or ASCII, OBJ, OFF) is\n"
    "sliced into layers; GeoJSON layers are files, or the *.json files of folders, in name\n"
    "order.  In-process on --jobs threads (default one per core), or on a medialpartd with\n"
    "--server.  Writes OUTDIR/NAME.result.json per layer and OUTDIR/summary.json (default\n"
    "OUTDIR: the current folder) and prints a table: z, robots, imbalance.\n"
    "      --layer-height H   slice a mesh every H mm (default 1), the first layer at H/2\n"
    "      --first-z Z        the first layer's height instead\n"
    "      --z Z1,Z2,...      slice at these heights instead\n"
    "      --axis x|y|z       the build direction (default z)\n"
    "      --units U          the mesh's units: mm (default), cm, m, in, micron, ft (3MF files say theirs)\n"
    "      --scale F          scale the mesh by F (after the units)\n"
    "      --rotate D         rotate the mesh by D degrees about z (then --rotate-x, --rotate-y: about x, y,\n"
    "                         applied x, then y, then z)\n"
    "      --center           centre the part on x = y = 0, its bottom on z = 0 (along --axis)\n"
    "      --jobs J           layers partitioned at once (default: one per core); with --server and a\n"
    "                         mesh, connections at once (default 4): the part goes as runs of 16 layers,\n"
    "                         each to whichever daemon the load balancer picks\n"
    "      --coherent         robots keep their place from layer to layer (the default): each\n"
    "                         layer starts from the sites of the one below (in runs of 16 layers)\n"
    "                         and robot ids follow the largest overlap; 'carried' in the table\n"
    "                         is the share of a layer printed by the same robot as below\n"
    "      --no-coherent      every layer on its own\n"
    "      --team N           plan the part for a team of N robots (default: the recommended team, from\n"
    "                         the makespan curve in summary.json 'team'); robot ids are 0..N-1 on every layer;\n"
    "                         --team 0: no team, every layer its own N\n"};

int cli_fail(int code, const char *fmt, const char *arg)
{
    fprintf(stderr, "medialpart: %s: ", mp_proto_code_name(code));
    fprintf(stderr, fmt, arg);
    fputc('\n', stderr);
    return mp_proto_code_exit(code); /* (the tables' exit column) */
}

void cli_print_usage(FILE *f)
{
    fputs(cli_usage[0], f);
    fputs(cli_usage[1], f);
}

/* Strict number parsing: the whole argument must be a number. */
static int num_arg(const char *name, const char *s, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || end == s || *end || !(v >= lo && v <= hi)) {
        fprintf(stderr, "medialpart: invalid_parameter: --%s expects a number in [%g, %g], got '%s'\n", name, lo, hi, s);
        return -1;
    }
    *out = v;
    return 0;
}

static int int_arg(const char *name, const char *s, double lo, double hi, int *out)
{
    double v;
    if (num_arg(name, s, lo, hi, &v)) return -1;
    if (v != (int)v) {
        fprintf(stderr, "medialpart: invalid_parameter: --%s expects an integer, got '%s'\n", name, s);
        return -1;
    }
    *out = (int)v;
    return 0;
}

/* --robot reach=R,line=W,speed=V,travel=T,walls=K,infill=D,wait=S: the
 * fields given change, the others keep their defaults. */
static int robot_arg(const char *spec, mp_robot *rb)
{
    static const char *const names[] = {"reach", "line", "speed", "travel", "walls", "infill", "wait", "min_cell"};
    for (const char *q = spec; *q;) {
        size_t n = strcspn(q, "="), k = 0;
        while (k < 8 && (strlen(names[k]) != n || strncmp(q, names[k], n))) k++;
        char *end = (char *)q;
        double v = k < 8 && q[n] == '=' ? strtod(q + n + 1, &end) : 0;
        if (k == 8 || q[n] != '=' || end == q + n + 1 || (*end && *end != ',')) {
            fprintf(stderr, "medialpart: invalid_parameter: --robot expects reach=R,line=W,speed=V,travel=T,walls=K"
                            "[,infill=D][,wait=S][,min_cell=A] (mm, mm/s, s, mm²), got '%s'\n", spec);
            return -1;
        }
        double *dst[] = {&rb->reach, &rb->line, &rb->speed, &rb->travel, NULL, &rb->infill, &rb->wait, &rb->min_cell};
        if (k == 4) rb->walls = v == (int)v && v >= 0 && v <= 100 ? (int)v : -1;
        else *dst[k] = v;
        q = *end ? end + 1 : end;
    }
    mp_error err;
    mp_params p;
    mp_params_init(&p);
    p.robot = *rb;
    if (mp_params_check(&p, &err)) {
        fprintf(stderr, "medialpart: invalid_parameter: --robot: %s\n", err.msg);
        return -1;
    }
    return 0;
}

/* --bases FILE: a JSON array of [x, y] (or {"x", "y"}), or lines "x y". */
static int bases_arg(const char *path, cli *c)
{
    size_t len, n = 0;
    int code;
    char why[512], *text = cli_slurp(path, &len, &code, why, sizeof why);
    if (!text) {
        fprintf(stderr, "medialpart: %s: --bases: %s\n", mp_proto_code_name(code), why);
        return -1;
    }
    const char *t = text + strspn(text, " \t\r\n");
    json_error_t je;
    json_t *doc = *t == '[' || *t == '{' ? json_loads(text, 0, &je) : NULL, *a = json_is_object(doc) ? json_object_get(doc, "bases") : doc;
    int bad = (*t == '[' || *t == '{') && !json_is_array(a);
    for (size_t k = 0; !bad && a && k < json_array_size(a); k++) {
        const json_t *b = json_array_get(a, k), *x = json_is_array(b) ? json_array_get(b, 0) : json_object_get(b, "x"),
                     *y = json_is_array(b) ? json_array_get(b, 1) : json_object_get(b, "y");
        bad = n == MP_MAX_ROBOTS || !json_is_number(x) || !json_is_number(y);
        if (!bad) c->bases[n++] = (mp_pt){json_number_value(x), json_number_value(y)};
    }
    for (char *p = (char *)t, *end; !bad && !doc && *p;) {
        double x = strtod(p, &end), y;
        if (end == p) { bad = 1; break; }
        p = end + strspn(end, " \t,;");
        y = strtod(p, &end);
        bad = end == p || n == MP_MAX_ROBOTS;
        if (!bad) c->bases[n++] = (mp_pt){x, y};
        p = end + strspn(end, " \t\r\n,;");
    }
    json_decref(doc);
    free(text);
    if (bad || n == 0) {
        fprintf(stderr, "medialpart: invalid_parameter: --bases %s: expected 1 to %d points, as a JSON array of [x, y] or "
                        "lines \"x y\" (mm)\n", path, MP_MAX_ROBOTS);
        return -1;
    }
    c->p.bases = c->bases;
    c->p.nbases = n;
    return 0;
}

/* Edit distance of a and b (short strings), for "did you mean". */
size_t cli_distance(const char *a, const char *b)
{
    size_t n = strlen(b), row[64];
    if (n >= 64) return 99;
    for (size_t j = 0; j <= n; j++) row[j] = j;
    for (size_t i = 1; a[i - 1]; i++) {
        size_t diag = row[0];
        row[0] = i;
        for (size_t j = 1; j <= n; j++) {
            size_t up = row[j], best = diag + (a[i - 1] != b[j - 1]);
            if (up + 1 < best) best = up + 1;
            if (row[j - 1] + 1 < best) best = row[j - 1] + 1;
            diag = up, row[j] = best;
        }
    }
    return row[n];
}

/* The error for an option getopt refused: unknown (with the nearest
 * known one) or missing its value.  Returns 2. */
static int bad_option(const struct option *opts, const char *arg, int missing)
{
    const char *name = arg;
    while (*name == '-') name++;
    char base[64];
    snprintf(base, sizeof base, "%.*s", (int)strcspn(name, "="), name);
    if (missing) {
        fprintf(stderr, "medialpart: invalid_parameter: %s needs a value (see medialpart --help)\n", arg);
        return 2;
    }
    const char *near = NULL;
    size_t best = 3;
    for (const struct option *o = opts; o->name; o++) {
        size_t d = cli_distance(base, o->name);
        if (d < best || (d == best && near && strlen(o->name) < strlen(near))) best = d, near = o->name;
    }
    if (near) fprintf(stderr, "medialpart: invalid_parameter: unknown option '%s' (did you mean --%s?)\n", arg, near);
    else fprintf(stderr, "medialpart: invalid_parameter: unknown option '%s' (medialpart --help lists them)\n", arg);
    return 2;
}

/* Parses the options of `partition`; returns 0, or the exit status. */
int cli_parse(int argc, char **argv, cli *c, int many)
{
    static const struct option opts[] = {
        {"output", 1, 0, 'o'},      {"svg", 1, 0, 1},           {"alpha", 1, 0, 2},       {"max-robots", 1, 0, 3},
        {"robots", 1, 0, 4},        {"samples", 1, 0, 5},       {"spacing", 1, 0, 6},     {"population", 1, 0, 7},
        {"generations", 1, 0, 8},   {"seed", 1, 0, 9},          {"mat", 0, 0, 10},        {"quiet", 0, 0, 'q'},
        {"stall", 1, 0, 11},        {"no-refine", 0, 0, 12},    {"prune-angle", 1, 0, 13}, {"help", 0, 0, 'h'},
        {"server", 1, 0, 14},       {"token", 1, 0, 15},        {"select-on", 1, 0, 16},  {"alpha-curve", 0, 0, 17},
        {"balance", 1, 0, 18},      {"min-part-area", 1, 0, 19}, {"max-work", 1, 0, 20},
        {"layer-height", 1, 0, 21}, {"first-z", 1, 0, 22},      {"z", 1, 0, 23},          {"axis", 1, 0, 24},
        {"jobs", 1, 0, 25},         {"geojson", 1, 0, 26},      {"coherent", 0, 0, 27},   {"no-coherent", 0, 0, 28},
        {"robot", 1, 0, 29},        {"bases", 1, 0, 30},        {"team", 1, 0, 31},       {"units", 1, 0, 32},
        {"scale", 1, 0, 33},        {"rotate", 1, 0, 34},       {"rotate-x", 1, 0, 35},   {"rotate-y", 1, 0, 36},
        {"center", 0, 0, 37},
        {0, 0, 0, 0}};
    int o, bad = 0;
    double d;
    opterr = 0; /* the messages below name the option and say what to do */
    while ((o = getopt_long(argc, argv, ":o:qh", opts, NULL)) != -1) {
        switch (o) {
        case 'o': c->output = optarg; break;
        case 1: c->svg = optarg; break;
        case 2: bad |= num_arg("alpha", optarg, 0, 1, &c->p.alpha); break;
        case 3: bad |= int_arg("max-robots", optarg, 0, MP_MAX_ROBOTS, &c->p.max_robots); break;
        case 4: bad |= int_arg("robots", optarg, 1, MP_MAX_ROBOTS, &c->p.robots); break;
        case 5: bad |= int_arg("samples", optarg, 16, MP_MAX_SAMPLES, &c->p.samples); break;
        case 6: bad |= num_arg("spacing", optarg, 1e-6, 1e7, &c->p.spacing); break;
        case 7: bad |= int_arg("population", optarg, 2, MP_MAX_POPULATION, &c->p.population); break;
        case 8: bad |= int_arg("generations", optarg, 0, MP_MAX_GENERATIONS, &c->p.generations); break;
        case 9:
            bad |= num_arg("seed", optarg, 0, 9007199254740992.0, &d);
            c->p.seed = (uint64_t)d;
            break;
        case 10: c->p.want_mat = 1; break;
        case 11: bad |= int_arg("stall", optarg, 1, MP_MAX_GENERATIONS, &c->p.stall); break;
        case 12: c->p.refine = 0; break;
        case 13: bad |= num_arg("prune-angle", optarg, 0, 179.999, &c->p.prune_angle); break;
        case 14: c->server = optarg; break;
        case 15: c->token = optarg; break;
        case 16:
            if (strcmp(optarg, "layer") && strcmp(optarg, "hull")) {
                fprintf(stderr, "medialpart: invalid_parameter: --select-on expects 'layer' or 'hull', got '%s'\n", optarg);
                bad = 1;
            }
            c->p.select_hull = !strcmp(optarg, "hull");
            break;
        case 17: c->alpha_curve = 1; break;
        case 18:
            if (strcmp(optarg, "ga") && strcmp(optarg, "exact") && strcmp(optarg, "time")) {
                fprintf(stderr, "medialpart: invalid_parameter: --balance expects 'exact', 'time' or 'ga', got '%s'\n",
                        optarg);
                bad = 1;
            }
            c->p.balance = !strcmp(optarg, "exact") ? MP_BALANCE_EXACT
                           : !strcmp(optarg, "time") ? MP_BALANCE_TIME : MP_BALANCE_GA;
            break;
        case 19: bad |= num_arg("min-part-area", optarg, 0, 1, &c->p.min_part_area); break;
        case 20: bad |= num_arg("max-work", optarg, 1e5, 1e15, &c->max_work); break;
        case 21: bad |= num_arg("layer-height", optarg, 1e-3, 1e6, &c->layer_height); break;
        case 22: bad |= num_arg("first-z", optarg, -1e7, 1e7, &c->first_z), c->has_first_z = 1; break;
        case 23: c->zs = optarg; break;
        case 24:
            if (strlen(optarg) != 1 || !strchr("xyz", optarg[0])) {
                fprintf(stderr, "medialpart: invalid_parameter: --axis expects x, y or z, got '%s'\n", optarg);
                bad = 1;
            } else {
                c->axis = optarg[0] - 'x';
            }
            break;
        case 25: bad |= int_arg("jobs", optarg, 1, 256, &c->jobs); break;
        case 26: c->geojson = optarg; break;
        case 27: c->coherent = 1; break;
        case 28: c->coherent = 0; break;
        case 29: bad |= robot_arg(optarg, &c->p.robot); break;
        case 30: bad |= bases_arg(optarg, c); break;
        case 32:
            if (!mp_mesh_units(optarg, &c->place.units_mm)) {
                fprintf(stderr, "medialpart: invalid_parameter: --units expects mm, cm, m, in, micron or ft, got '%s'\n",
                        optarg);
                bad = 1;
            }
            c->units = optarg;
            break;
        case 33: bad |= num_arg("scale", optarg, 1e-9, 1e6, &c->place.scale); break;
        case 34: bad |= num_arg("rotate", optarg, -3600, 3600, &c->place.rotate[2]); break;
        case 35: bad |= num_arg("rotate-x", optarg, -3600, 3600, &c->place.rotate[0]); break;
        case 36: bad |= num_arg("rotate-y", optarg, -3600, 3600, &c->place.rotate[1]); break;
        case 37: c->place.center = 1; break;
        case 31:
            bad |= int_arg("team", optarg, 0, MP_MAX_ROBOTS, &c->team);
            if (c->team == 0) c->team = -1; /* --team 0: no team, every layer its own N */
            break;
        case 'q': c->quiet = 1; break;
        case 'h': cli_print_usage(stdout); exit(0);
        case ':': return bad_option(opts, argv[optind - 1], 1);
        default: {
            char shortopt[3] = {'-', (char)optopt, 0};
            return bad_option(opts, optopt ? shortopt : argv[optind - 1], 0);
        }
        }
    }
    if (bad) return 2;
    if (many ? optind >= argc : optind + 1 != argc) {
        fputs(many ? "medialpart: invalid_parameter: part needs LAYER files or folders\n"
                   : "medialpart: invalid_parameter: partition needs exactly one LAYER file ('-' for stdin)\n", stderr);
        return 2;
    }
    c->input = argv[optind];
    c->inputs = (const char *const *)argv + optind;
    c->ninputs = (size_t)(argc - optind);
    return 0;
}

