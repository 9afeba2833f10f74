/*
 * gcode.c - the robots' program files (--gcode DIR): DIR/robot_K.gcode
 * per robot K of the team, the header and --gcode-start first, then every
 * layer's program (mp_gcode_layer), then --gcode-end.  Each file is
 * written as DIR/robot_K.gcode.tmp and renamed when all are complete, so
 * a failed run leaves no half program under the real name.  The programs
 * are the core's (a part's: the plan's GCODE stage, the same text the
 * daemon sends; a layer's: mp_gcode_team); only the files are the CLI's.
 */
#include "cli.h"
#include "codes.h"
#include "members.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* The files being written: DIR/robot_K.gcode.tmp until all are whole. */
typedef struct files {
    const cli *c;
    size_t team;
    FILE **f;       /* team entries */
    char **path;    /* the final names */
    char *start, *end; /* the templates' text (owned) */
    int bad;
} files;

int cli_gcode_check(cli *c, int part)
{
    double most = MP_PROTO_MAX_BEAD * c->p.robot.line;
    int lh = mp_proto_member_index("layer_height"), given = mp_proto_members_given(&c->m, "layer_height");
    if (part && c->gcode && !given && !c->zs) mp_proto_members_set(&c->m, (size_t)lh, c->p.robot.height), given = 1; /* (a print) */
    if (part && !c->zs && given) mp_proto_print_beads(&c->p, c->m.layer_height);
    double h = part && c->gcode && given ? c->m.layer_height : c->p.robot.height;
    if (!c->gcode || h <= most) return 0;
    char why[400];
    snprintf(why, sizeof why,
             "--gcode: a %g mm layer is more than a %g mm line can print (at most %g x the line, %g mm, as PrusaSlicer "
             "allows for its nozzle): give %s %g or less, or a wider robot.line",
             h, c->p.robot.line, MP_PROTO_MAX_BEAD, most, part ? "--layer-height" : "--robot height=", most);
    return cli_fail(MP_EPARAM, "%s", why);
}

static char *template_of(const char *path, int *rc)
{
    size_t len;
    int code;
    char why[512];
    if (!path) return NULL;
    char *t = cli_slurp(path, &len, &code, why, sizeof why);
    if (!t) *rc = cli_fail(code, "%s", why);
    return t;
}

static void emit(files *g, size_t k, const char *s)
{
    if (s && fputs(s, g->f[k]) < 0) g->bad = 1;
}

/* Opens the team's files and reads the templates: 0 or the exit status. */
static int open_files(files *g, const cli *c, size_t team)
{
    int rc = 0;
    memset(g, 0, sizeof *g);
    g->c = c, g->team = team;
    g->start = template_of(c->gcode_start, &rc);
    if (!rc) g->end = template_of(c->gcode_end, &rc);
    if (rc) return rc;
    mkdir(c->gcode, 0777);
    g->f = calloc(team, sizeof *g->f), g->path = calloc(team, sizeof *g->path);
    if (!g->f || !g->path) return cli_fail(MP_ENOMEM, "%s", "out of memory");
    for (size_t k = 0; k < team; k++) {
        char tmp[1200];
        size_t n = strlen(c->gcode) + 32;
        if (!(g->path[k] = malloc(n))) return cli_fail(MP_ENOMEM, "%s", "out of memory");
        snprintf(g->path[k], n, "%s/robot_%zu.gcode", c->gcode, k);
        snprintf(tmp, sizeof tmp, "%s.tmp", g->path[k]);
        if (!(g->f[k] = fopen(tmp, "w"))) return cli_fail(MP_EFILE, "cannot write '%s'", tmp);
    }
    return 0;
}

/* Robot k's head, then --gcode-start. */
static void head(files *g, size_t k, const char *text)
{
    emit(g, k, text), emit(g, k, g->start);
}

/* Closes the files: renamed to their names when ok and all were written,
 * else removed.  0 or the exit status. */
static int close_files(files *g, int ok)
{
    int rc = 0;
    for (size_t k = 0; g->f && k < g->team; k++) {
        if (!g->f[k]) continue;
        if (ok) emit(g, k, g->end);
        if (fclose(g->f[k])) g->bad = 1;
        char tmp[1200];
        snprintf(tmp, sizeof tmp, "%s.tmp", g->path[k]);
        if (ok && !g->bad && rename(tmp, g->path[k])) g->bad = 1;
        if (!ok || g->bad) remove(tmp);
    }
    if (ok && g->bad) rc = cli_fail(MP_EFILE, "cannot write the G-code in '%s'", g->c->gcode);
    for (size_t k = 0; g->path && k < g->team; k++) free(g->path[k]);
    free(g->f), free(g->path), free(g->start), free(g->end);
    return rc;
}

int cli_gcode_part(const cli *c, const mp_plan *p)
{
    const char *why;
    int code = mp_plan_gcode_status(p, &why);
    if (code != MP_OK) return cli_fail(code, "--gcode: %s", why);
    files g;
    size_t team = mp_plan_gcode_team(p);
    int rc = open_files(&g, c, team);
    for (size_t k = 0; !rc && k < team; k++) head(&g, k, mp_plan_gcode_head(p, k));
    for (size_t L = 0; !rc && L < mp_plan_count(p); L++)
        for (size_t k = 0; k < team; k++) emit(&g, k, mp_plan_gcode(p, L, k));
    int rc2 = close_files(&g, !rc);
    return rc ? rc : rc2;
}

int cli_gcode_partition(const cli *c, const mp_result *r, double z)
{
    size_t team = 0;
    mp_pt at[MP_MAX_ROBOTS] = {{0, 0}};
    for (int k = 0; k < r->robots; k++) {
        team = r->cells[k].robot + 1 > team ? r->cells[k].robot + 1 : team;
        if (r->cells[k].robot < MP_MAX_ROBOTS) at[r->cells[k].robot] = r->cells[k].from;
    }
    if (team > MP_MAX_ROBOTS) return cli_fail(MP_EPARAM, "--gcode: %s", "a robot id past MP_MAX_ROBOTS");
    files g;
    mp_error err;
    mp_gcode_opts o = mp_gcode_defaults(0, z);
    o.robot_frame = c->gcode_robot_frame;
    char *text[MP_MAX_ROBOTS] = {NULL};
    int rc = open_files(&g, c, team);
    for (size_t k = 0; !rc && k < team; k++) {
        char *h = NULL;
        if (mp_gcode_header(&c->p, k, &at[k], &o, &h, &err) != MP_OK) rc = cli_fail(err.code, "%s", err.msg);
        else head(&g, k, h);
        free(h);
    }
    if (!rc && mp_gcode_team(r, &o, team, at, text, &err) != MP_OK) rc = cli_fail(err.code, "%s", err.msg);
    for (size_t k = 0; k < team; k++) {
        if (!rc) emit(&g, k, text[k]);
        free(text[k]);
    }
    int rc2 = close_files(&g, !rc);
    return rc ? rc : rc2;
}
