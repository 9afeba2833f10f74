/*
 * options.c - the command line's words: the help text, the options of
 * partition and part (cli_parse, with "did you mean"), the robot model's
 * and the bases' arguments, and the one exit rule (cli_fail).
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <getopt.h>
#include <jansson.h>
#include <math.h>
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
#include "members.h"
#include "mesh.h"
#include "request.h"
#include "result.h"
#include "svg.h"

/* The help text around the parameters' (made from MP_PARAMS). */
static const char usage_head[] =
    "usage: medialpart partition LAYER.json [options] [--server HOST:PORT]\n"
    "       medialpart part MODEL.stl|.obj|.off|.3mf | LAYERS_DIR_OR_FILES... [-o OUTDIR] [--server HOST:PORT]\n"
    "                       [options]\n"
    "       medialpart --version | --help | --parameters | --errors\n"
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
    "      --gcode DIR        write each robot's program, DIR/robot_K.gcode (Marlin: G90, M83; a '; SYNC layer L'\n"
    "                         barrier per layer, the schedule's waits as G4 dwells at the robot's park)\n"
    "      --gcode-start FILE, --gcode-end FILE  text put at the start (after the header) and the end of each\n"
    "                         program\n"
    "      --gcode-frame F    cell (default: the cell's coordinates) or robot (each robot's base at 0, 0)\n"
    "                         (the beads are robot.height high: part's --layer-height when a line prints\n"
    "                         it; more than 0.8 x robot.line is refused with --gcode)\n"
    "      --csv FILE         part: the plan as CSV, a row per layer and robot: area, toolpath, time, and when\n"
    "                         it starts and ends printing from the part's start\n"
    "      --3mf FILE         part: the cells as solids, an object 'robot K' per robot (3MF), each layer's\n"
    "                         cells over its slab: a slicer shows who prints what\n"
    "      --bases FILE       pin the robots: robot k stands at point k of FILE (JSON [[x, y], ...] or lines\n"
    "                         \"x y\"), its site is the boundary point nearest to it, it prints within reach\n"
    "      --max-work W       refuse (too_large) a layer whose placement needs more than W face\n"
    "                         evaluations (default 6e7, a few seconds; in-process only)\n"
    "      --alpha-curve      print the robot count for every alpha as a table (the JSON only with -o)\n"
    "      --server HOST:PORT compute on a medialpartd instead of in-process (same output)\n"
    "      --token T          the daemon's auth token, if it has one\n"
    "      --server-timeout S a daemon silent for S seconds (no event at all) while it has our jobs is taken\n"
    "                         for hung: the connection is dropped and the jobs sent again, through a\n"
    "                         balancer to another daemon (default 120: 20 times the longest layer at the\n"
    "                         default cost limit)\n"
    "  -q, --quiet            no progress bar\n"
    "\n"
    "parameters (the request's params members, medialpart --parameters lists them as a table):\n";

static const char usage_part[] =
    "\n"
    "part partitions every layer of a whole part: a mesh (STL binary or ASCII, OBJ, OFF, 3MF) is\n"
    "sliced into layers; GeoJSON layers are files, or the *.json files of folders, in name\n"
    "order.  In-process on --jobs threads (default one per core), or on a medialpartd with\n"
    "--server.  Writes OUTDIR/NAME.result.json per layer and OUTDIR/summary.json (default\n"
    "OUTDIR: the current folder) and prints a table: z, robots, imbalance.\n"
    "part members (the request's, medialpart --parameters lists them as a table too):\n";

static const char usage_tail[] =
    "      --z Z1,Z2,...      slice at these heights instead\n"
    "      --rotate D         rotate the mesh by D degrees about z (then --rotate-x, --rotate-y: about x, y,\n"
    "                         applied x, then y, then z)\n"
    "      --jobs J           layers partitioned at once (default: one per core); with --server and a\n"
    "                         mesh, connections at once (default 4): the part goes as runs of 16 layers,\n"
    "                         each to whichever daemon the load balancer picks\n"
    "      --coherent         robots keep their place from layer to layer (the default): each\n"
    "                         layer starts from the sites of the one below (in runs of 16 layers)\n"
    "                         and robot ids follow the largest overlap; 'carried' in the table\n"
    "                         is the share of a layer printed by the same robot as below\n"
    "      --no-coherent      every layer on its own\n";

#define HELP_COLUMN 25 /* where the options' texts start */
#define HELP_WIDTH 108 /* where they wrap */

/* Prints text from column col, wrapped at HELP_WIDTH onto lines indented
 * to indent, then a newline. */
static void wrap(FILE *f, const char *text, size_t col, size_t indent)
{
    while (*text) {
        size_t room = HELP_WIDTH - col, n = strlen(text);
        if (n > room) {
            n = room;
            while (n > 0 && text[n] != ' ') n--;
            if (n == 0) n = strcspn(text, " ");
        }
        fprintf(f, "%.*s", (int)n, text);
        text += n;
        text += strspn(text, " ");
        if (*text) fprintf(f, "\n%*s", (int)indent, ""), col = indent;
    }
    fputc('\n', f);
}

/* A row's option: --NAME (a flag on by default: --no-NAME), '_' as '-'. */
static void option_name(const mp_param_info *row, char *buf, size_t n)
{
    snprintf(buf, n, "%s%s", row->type == MP_PARAM_FLAG && row->def ? "no-" : "", row->name);
    for (char *q = buf; *q; q++)
        if (*q == '_') *q = '-';
}

/* A row's default as text: its word (quoted: 'exact'), true or false,
 * or its number. */
static void default_text(const mp_param_info *row, int quoted, char *buf, size_t n)
{
    char w[32];
    if (row->type == MP_PARAM_WORD) {
        mp_param_word_at(row, (int)row->def, w, sizeof w);
        snprintf(buf, n, quoted ? "'%s'" : "%s", w);
    } else if (row->type == MP_PARAM_FLAG) {
        snprintf(buf, n, "%s", row->def ? "true" : "false");
    } else {
        mp_param_number(row->def, buf, n);
    }
}

/* A row's help: its text, default and range ("with"/"without" for flags). */
static void row_help(const mp_param_info *row, char *buf, size_t n)
{
    char what[160], def[48];
    mp_param_describe(row, what, sizeof what);
    default_text(row, 1, def, sizeof def);
    if (row->type == MP_PARAM_FLAG) snprintf(buf, n, "%s %s", row->def ? "without" : "with", row->help);
    else snprintf(buf, n, "%s (default %s; %s)", row->help, def, what);
}

/* A row as the help's option line: --NAME ARG, its help wrapped. */
static void print_option(FILE *f, const mp_param_info *row)
{
    char opt[64], help[512];
    option_name(row, opt, sizeof opt);
    size_t col = 8 + strlen(opt) + (*row->arg ? strlen(row->arg) + 1 : 0); /* after "      --" */
    size_t pad = col + 1 < HELP_COLUMN ? HELP_COLUMN - col : 1;
    fprintf(f, "      --%s%s%s%*s", opt, *row->arg ? " " : "", row->arg, (int)pad, "");
    row_help(row, help, sizeof help);
    wrap(f, help, col + pad, HELP_COLUMN);
}

void cli_print_usage(FILE *f)
{
    char opt[64], help[512];
    fputs(usage_head, f);
    for (size_t k = 0; k < mp_param_count(); k++)
        if (strncmp(mp_param_at(k)->name, "robot.", 6)) print_option(f, mp_param_at(k));
    fputs("      --robot SPEC       the robot model as KEY=V,KEY=V,... (the keys not given keep their defaults);\n"
          "                         cells get reach_mm, toolpath_mm and time_s, no cell extends past the reach\n"
          "                         (robots are added, or the layer is 'unreachable'):\n", f);
    for (size_t k = 0; k < mp_param_count(); k++) {
        const mp_param_info *row = mp_param_at(k);
        if (strncmp(row->name, "robot.", 6)) continue;
        snprintf(opt, sizeof opt, "%s=%s", row->name + 6, row->arg);
        fprintf(f, "%*s%-13s", HELP_COLUMN + 2, "", opt);
        row_help(row, help, sizeof help);
        wrap(f, help, HELP_COLUMN + 15, HELP_COLUMN + 15);
    }
    fputs(usage_part, f);
    for (size_t k = 0; k < mp_proto_member_count(); k++) print_option(f, mp_proto_member_at(k));
    fputs(usage_tail, f);
}

/* One table of rows as Markdown; robot = the robot's rows (--robot KEY=V). */
static void print_table(FILE *f, const char *json, const mp_param_info *(*at)(size_t), size_t n)
{
    char opt[64], what[160], def[48];
    fprintf(f, "| JSON (%s) | option | default | takes | meaning |\n|---|---|---|---|---|\n", json);
    for (size_t k = 0; k < n; k++) {
        const mp_param_info *row = at(k);
        int robot = !strncmp(row->name, "robot.", 6);
        option_name(row, opt, sizeof opt);
        mp_param_describe(row, what, sizeof what);
        default_text(row, 0, def, sizeof def);
        fprintf(f, "| `%s` | `%s%s%s%s` | %s | %s | %s |\n", row->name, robot ? "--robot " : "--",
                robot ? row->name + 6 : opt, robot || *row->arg ? (robot ? "=" : " ") : "", row->arg, def, what,
                row->help);
    }
}

/* --parameters: MP_PARAMS and the part members (members.h) as Markdown
 * tables (the documentation's list, docs/reference.md, is this). */
void cli_print_parameters(FILE *f)
{
    print_table(f, "params.", mp_param_at, mp_param_count());
    fputs("\n", f);
    print_table(f, "a part's request", mp_proto_member_at, mp_proto_member_count());
}

/* --errors: both error tables (the core's MP_ERRORS, the protocol's
 * MP_PROTO_ERRORS) as one Markdown table: the wire name, the command
 * line's exit status, the Modbus bridge's register 7 value, the daemon's
 * HTTP status and the description (docs/reference.md holds it). */
void cli_print_errors(FILE *f)
{
    fputs("| code | exit status | Modbus register 7 | HTTP status | description |\n|---|---|---|---|---|\n", f);
    for (int k = 1; k < MP_PROTO_LAST; k++) {
        if (k >= MP__NCODES && k <= MP_PROTO_FIRST) continue;
        fprintf(f, "| `%s` | %d | %d | %d | %s |\n", mp_proto_code_name(k), mp_proto_code_exit(k), mp_proto_code_register(k),
                mp_proto_code_http(k), mp_proto_strerror(k));
    }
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

/* --NAME V for a row (opt names it in the error): a number or a word,
 * checked by the row, into *out. */
static int param_arg(const mp_param_info *row, const char *opt, const char *s, double *out)
{
    double v = NAN;
    mp_error err;
    if (row->type == MP_PARAM_WORD) {
        v = mp_param_word(row, s);
    } else {
        char *end;
        errno = 0;
        v = strtod(s, &end);
        if (errno || end == s || *end) v = NAN;
    }
    if (row->type == MP_PARAM_WORD ? v < 0 : mp_param_check(row, v, &err) != MP_OK) {
        char what[160];
        mp_param_describe(row, what, sizeof what);
        fprintf(stderr, "medialpart: invalid_parameter: --%s expects %s, got '%s'\n", opt, what, s);
        return -1;
    }
    *out = v;
    return 0;
}

/* --robot KEY=V,KEY=V,...: the robot.* rows given change, the others keep
 * their values. */
static int robot_arg(const char *spec, mp_params *p)
{
    for (const char *q = spec; *q;) {
        size_t n = strcspn(q, "="), len = strcspn(q, ",");
        char name[80], opt[80], value[64];
        snprintf(name, sizeof name, "robot.%.*s", (int)(n < 60 ? n : 60), q);
        int k = n < len ? mp_param_index(name) : -1;
        const mp_param_info *near = n < len && k < 0 ? mp_param_near(mp_param_at(0), mp_param_count(), "robot.", name + 6) : NULL;
        if (near) {
            fprintf(stderr, "medialpart: invalid_parameter: --robot: unknown key '%s' (did you mean %s?)\n", name + 6, near->name + 6);
            return -1;
        }
        if (k < 0 || len - n - 1 >= sizeof value) {
            char keys[200] = "";
            for (size_t j = 0, m = 0; j < mp_param_count(); j++)
                if (!strncmp(mp_param_at(j)->name, "robot.", 6))
                    m += (size_t)snprintf(keys + m, m < sizeof keys ? sizeof keys - m : 0, "%s%s=%s", m ? "," : "",
                                          mp_param_at(j)->name + 6, mp_param_at(j)->arg);
            if (n < len) fprintf(stderr, "medialpart: invalid_parameter: --robot: unknown key '%s' (the keys: %s)\n", name + 6, keys);
            else fprintf(stderr, "medialpart: invalid_parameter: --robot expects KEY=V,... of %s, got '%s'\n", keys, spec);
            return -1;
        }
        snprintf(value, sizeof value, "%.*s", (int)(len - n - 1), q + n + 1);
        snprintf(opt, sizeof opt, "robot %s", name + 6);
        double v;
        if (param_arg(mp_param_at((size_t)k), opt, value, &v)) return -1;
        mp_param_set(p, (size_t)k, v);
        q += len + (q[len] == ',');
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
        size_t d = mp_param_distance(base, o->name);
        if (d < best || (d == best && near && strlen(o->name) < strlen(near))) best = d, near = o->name;
    }
    if (near) fprintf(stderr, "medialpart: invalid_parameter: unknown option '%s' (did you mean --%s?)\n", arg, near);
    else fprintf(stderr, "medialpart: invalid_parameter: unknown option '%s' (medialpart --help lists them)\n", arg);
    return 2;
}

/* The options' ids past the characters: the command line's own, then
 * OPT_PARAM + k for row k of MP_PARAMS, OPT_MEMBER + k for row k of the
 * part members (members.h). */
enum {
    OPT_SVG = 256, OPT_GEOJSON, OPT_BASES, OPT_MAX_WORK, OPT_ALPHA_CURVE, OPT_SERVER, OPT_TOKEN, OPT_SERVER_TIMEOUT, OPT_ROBOT,
    OPT_Z, OPT_ROTATE, OPT_ROTATE_X, OPT_ROTATE_Y, OPT_JOBS, OPT_COHERENT, OPT_NO_COHERENT, OPT_GCODE, OPT_GCODE_START,
    OPT_GCODE_END, OPT_GCODE_FRAME, OPT_CSV, OPT_3MF,
    OPT_PARAM = 512,
    OPT_MEMBER = 1024
};
#define CLI_MAX_ROWS 64 /* rows of each table the option table has room for */

static const struct option fixed[] = {
    {"output", 1, 0, 'o'},           {"quiet", 0, 0, 'q'},          {"help", 0, 0, 'h'},
    {"svg", 1, 0, OPT_SVG},           {"geojson", 1, 0, OPT_GEOJSON}, {"bases", 1, 0, OPT_BASES},
    {"max-work", 1, 0, OPT_MAX_WORK}, {"alpha-curve", 0, 0, OPT_ALPHA_CURVE},
    {"server", 1, 0, OPT_SERVER},     {"token", 1, 0, OPT_TOKEN},    {"server-timeout", 1, 0, OPT_SERVER_TIMEOUT},    {"robot", 1, 0, OPT_ROBOT},
    {"z", 1, 0, OPT_Z},               {"rotate", 1, 0, OPT_ROTATE},  {"rotate-x", 1, 0, OPT_ROTATE_X},
    {"rotate-y", 1, 0, OPT_ROTATE_Y}, {"jobs", 1, 0, OPT_JOBS},      {"coherent", 0, 0, OPT_COHERENT},
    {"no-coherent", 0, 0, OPT_NO_COHERENT}, {"gcode", 1, 0, OPT_GCODE}, {"gcode-start", 1, 0, OPT_GCODE_START},
    {"gcode-end", 1, 0, OPT_GCODE_END},  {"gcode-frame", 1, 0, OPT_GCODE_FRAME}, {"csv", 1, 0, OPT_CSV}, {"3mf", 1, 0, OPT_3MF}};
#define NFIXED (sizeof fixed / sizeof *fixed)

/* The option table: the fixed options, then one per row of the two
 * tables (not the robot's rows: they are --robot's keys). */
static const struct option *options(void)
{
    static struct option opts[NFIXED + 2 * CLI_MAX_ROWS + 1];
    static char names[2][CLI_MAX_ROWS][40];
    size_t n = NFIXED;
    memcpy(opts, fixed, sizeof fixed);
    for (int t = 0; t < 2; t++)
        for (size_t k = 0; k < (t ? mp_proto_member_count() : mp_param_count()) && k < CLI_MAX_ROWS; k++) {
            const mp_param_info *row = t ? mp_proto_member_at(k) : mp_param_at(k);
            if (!strncmp(row->name, "robot.", 6)) continue;
            option_name(row, names[t][k], sizeof names[t][k]);
            opts[n++] = (struct option){names[t][k], row->type != MP_PARAM_FLAG, 0, (t ? OPT_MEMBER : OPT_PARAM) + (int)k};
        }
    opts[n] = (struct option){0, 0, 0, 0};
    return opts;
}

/* An option of one of the two tables: its row's value, into c. */
static int row_option(int o, const char *arg, cli *c)
{
    int member = o >= OPT_MEMBER;
    size_t k = (size_t)(o - (member ? OPT_MEMBER : OPT_PARAM));
    const mp_param_info *row = member ? mp_proto_member_at(k) : mp_param_at(k);
    char opt[40];
    double v = !row->def;
    option_name(row, opt, sizeof opt);
    if (row->type != MP_PARAM_FLAG && param_arg(row, opt, arg, &v)) return 1;
    if (member) mp_proto_members_set(&c->m, k, v); /* (the table's field: members.h) */
    else mp_param_set(&c->p, k, v);
    return 0;
}

/* The part command's own options (meshes and whole parts). */
static int part_option(int o, cli *c)
{
    int bad = 0;
    switch (o) {
    case OPT_Z: c->zs = optarg; break;
    case OPT_ROTATE: bad |= num_arg("rotate", optarg, -3600, 3600, &c->rotate[2]); break;
    case OPT_ROTATE_X: bad |= num_arg("rotate-x", optarg, -3600, 3600, &c->rotate[0]); break;
    case OPT_ROTATE_Y: bad |= num_arg("rotate-y", optarg, -3600, 3600, &c->rotate[1]); break;
    case OPT_JOBS: bad |= int_arg("jobs", optarg, 1, 256, &c->jobs); break;
    case OPT_COHERENT: c->coherent = 1; break;
    case OPT_NO_COHERENT: c->coherent = 0; break;
    }
    return bad;
}

/* Parses the options of `partition` and `part`; returns 0, or the exit
 * status. */
int cli_parse(int argc, char **argv, cli *c, int many)
{
    const struct option *opts = options();
    int o, bad = 0;
    opterr = 0; /* the messages below name the option and say what to do */
    if (!c->server_timeout_s) c->server_timeout_s = CLI_SERVER_TIMEOUT_S;
    while ((o = getopt_long(argc, argv, ":o:qh", opts, NULL)) != -1) {
        if (o >= OPT_PARAM) {
            bad |= row_option(o, optarg, c);
            continue;
        }
        switch (o) {
        case 'o': /* (part: a folder; "out/" is "out") */
            for (size_t n = strlen(optarg); n > 1 && optarg[n - 1] == '/'; n--) optarg[n - 1] = 0;
            c->output = optarg;
            break;
        case 'q': c->quiet = 1; break;
        case 'h': cli_print_usage(stdout); exit(0);
        case OPT_SVG: c->svg = optarg; break;
        case OPT_GCODE: c->gcode = optarg; break;
        case OPT_CSV: c->csv = optarg; break;
        case OPT_3MF: c->solids = optarg; break;
        case OPT_GCODE_START: c->gcode_start = optarg; break;
        case OPT_GCODE_END: c->gcode_end = optarg; break;
        case OPT_GCODE_FRAME:
            if (strcmp(optarg, "robot") && strcmp(optarg, "cell"))
                return cli_fail(MP_EPARAM, "--gcode-frame is 'cell' (the cell's coordinates) or 'robot' (each robot's base at the origin), not '%s'", optarg);
            c->gcode_robot_frame = !strcmp(optarg, "robot");
            break;
        case OPT_GEOJSON: c->geojson = optarg; break;
        case OPT_BASES: bad |= bases_arg(optarg, c); break;
        case OPT_MAX_WORK: bad |= num_arg("max-work", optarg, 1e5, 1e15, &c->max_work); break;
        case OPT_ALPHA_CURVE: c->alpha_curve = 1; break;
        case OPT_SERVER: c->server = optarg; break;
        case OPT_TOKEN: c->token = optarg; break;
        case OPT_SERVER_TIMEOUT: bad |= num_arg("server-timeout", optarg, 0.1, 86400, &c->server_timeout_s); break;
        case OPT_ROBOT: bad |= robot_arg(optarg, &c->p); break;
        case ':': return bad_option(opts, argv[optind - 1], 1);
        case '?': {
            char shortopt[3] = {'-', (char)optopt, 0};
            return bad_option(opts, optopt ? shortopt : argv[optind - 1], 0);
        }
        default: bad |= part_option(o, c); break;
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

