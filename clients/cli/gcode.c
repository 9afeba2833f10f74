/*
 * gcode.c - the robots' program files (--gcode DIR): DIR/robot_K.gcode
 * per robot K of the team, the header and --gcode-start first, then every
 * layer's program (mp_gcode_layer), then --gcode-end.  Each file is
 * written as DIR/robot_K.gcode.tmp and renamed when all are complete, so
 * a failed run leaves no half program under the real name.  A robot of
 * the team with no cell on a layer still meets the layer's SYNC, parked
 * (at its base; mobile robots where they last parked).
 */
#include "cli.h"
#include "codes.h"
#include "members.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

struct cli_gcode {
    const cli *c;
    size_t team;
    FILE **f;       /* team entries */
    char **path;    /* the final names */
    mp_pt *park;    /* where each robot waits when it has no cell */
    int *has_park;
    const char *end; /* --gcode-end's text (owned) */
    int bad;
};

int cli_gcode_check(cli *c, int part)
{
    double most = MP_PROTO_MAX_BEAD * c->p.robot.line;
    if (part && c->gcode && c->layer_height == 0 && !c->zs) c->layer_height = c->p.robot.height; /* (a print) */
    if (part && !c->zs) mp_proto_print_beads(&c->p, c->layer_height);
    double h = part && c->gcode && c->layer_height > 0 ? c->layer_height : c->p.robot.height;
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

static void emit(cli_gcode *g, size_t k, const char *s)
{
    if (s && fputs(s, g->f[k]) < 0) g->bad = 1;
}

int cli_gcode_open(const cli *c, size_t team, const mp_pt *bases, cli_gcode **out)
{
    int rc = 0;
    char *start = template_of(c->gcode_start, &rc), *end = rc ? NULL : template_of(c->gcode_end, &rc);
    cli_gcode *g = rc ? NULL : calloc(1, sizeof *g);
    *out = NULL;
    if (rc || !g) {
        free(start), free(end);
        return rc ? rc : cli_fail(MP_ENOMEM, "%s", "out of memory");
    }
    mkdir(c->gcode, 0777);
    g->c = c, g->team = team, g->end = end;
    g->f = calloc(team, sizeof *g->f), g->path = calloc(team, sizeof *g->path);
    g->park = calloc(team, sizeof *g->park), g->has_park = calloc(team, sizeof *g->has_park);
    mp_gcode_opts o = mp_gcode_defaults(0, 0);
    o.robot_frame = c->gcode_robot_frame;
    for (size_t k = 0; g->f && g->path && g->park && g->has_park && k < team && !rc; k++) {
        char tmp[1200], *head = NULL;
        mp_error err;
        size_t n = strlen(c->gcode) + 32;
        if (!(g->path[k] = malloc(n))) break;
        snprintf(g->path[k], n, "%s/robot_%zu.gcode", c->gcode, k);
        snprintf(tmp, sizeof tmp, "%s.tmp", g->path[k]);
        if (!(g->f[k] = fopen(tmp, "w"))) {
            rc = cli_fail(MP_EFILE, "cannot write '%s'", tmp);
            break;
        }
        if (bases) g->park[k] = bases[k], g->has_park[k] = 1;
        if (mp_gcode_header(&c->p, k, bases ? &bases[k] : NULL, &o, &head, &err) != MP_OK) {
            rc = cli_fail(err.code, "%s", err.msg);
            break;
        }
        emit(g, k, head), emit(g, k, start);
        free(head);
    }
    free(start);
    if (!rc && (!g->f || !g->path || !g->park || !g->has_park)) rc = cli_fail(MP_ENOMEM, "%s", "out of memory");
    *out = g;
    return rc;
}

/* A robot with no cell on layer L: parked (where it last was) at the SYNC. */
static void idle(cli_gcode *g, size_t k, int layer, double z)
{
    char line[200];
    mp_pt o = g->c->gcode_robot_frame ? g->park[k] : (mp_pt){0, 0};
    if (g->has_park[k])
        snprintf(line, sizeof line, "G0 X%.3f Y%.3f Z%.3f F%.0f\n", g->park[k].x - o.x, g->park[k].y - o.y, z + MP_GCODE_HOP,
                 round(g->c->p.robot.travel * 60));
    emit(g, k, g->has_park[k] ? line : NULL);
    snprintf(line, sizeof line, "; SYNC layer %d\n; LAYER_Z = %.3f\n; idle: no cell on this layer\n", layer, z);
    emit(g, k, line);
}

int cli_gcode_layer(cli_gcode *g, const mp_result *r, int layer, double z)
{
    mp_gcode_opts o = mp_gcode_defaults(layer, z);
    o.robot_frame = g->c->gcode_robot_frame;
    char **text = calloc((size_t)r->robots + 1, sizeof *text);
    char *done = calloc(g->team + 1, 1);
    mp_error err;
    int rc = text && done ? 0 : cli_fail(MP_ENOMEM, "%s", "out of memory");
    if (!rc && mp_gcode_layer(r, &o, text, NULL, &err) != MP_OK) rc = cli_fail(err.code, "%s", err.msg);
    for (size_t k = 0; !rc && k < (size_t)r->robots; k++) {
        size_t id = r->cells[k].robot;
        if (id >= g->team) continue; /* (not the team's: cannot happen for a plan's layer) */
        emit(g, id, text[k]);
        done[id] = 1;
    }
    for (size_t id = 0; !rc && id < g->team; id++)
        if (!done[id]) idle(g, id, layer, z);
    for (size_t k = 0; text && k < (size_t)r->robots; k++) free(text[k]);
    free(text), free(done);
    return rc;
}

int cli_gcode_close(cli_gcode *g, int ok)
{
    if (!g) return 0;
    int rc = 0;
    for (size_t k = 0; k < g->team; k++) {
        if (!g->f || !g->f[k]) continue;
        if (ok) emit(g, k, g->end);
        if (fclose(g->f[k])) g->bad = 1;
        char tmp[1200];
        snprintf(tmp, sizeof tmp, "%s.tmp", g->path[k]);
        if (ok && !g->bad && rename(tmp, g->path[k])) g->bad = 1;
        if (!ok || g->bad) remove(tmp);
    }
    if (ok && g->bad) rc = cli_fail(MP_EFILE, "cannot write the G-code in '%s'", g->c->gcode);
    for (size_t k = 0; g->path && k < g->team; k++) free(g->path[k]);
    free(g->f), free(g->path), free(g->park), free(g->has_park), free((char *)g->end);
    free(g);
    return rc;
}
