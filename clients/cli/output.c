/*
 * output.c - what the command line shows and writes of a result: GeoJSON,
 * the alpha curve's table and warning, the progress bar (files are read
 * and written through io.c).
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


void cli_curve(const cli *c, const mp_result *r)
{
    double a = r->params.alpha;
    if (r->stop_margin < CLI_STEP_WARN) {
        for (size_t k = 0; k < r->nalpha; k++) {
            const mp_alpha_step *s = &r->alpha_curve[k];
            if (!(s->from < a && a <= s->to)) continue;
            const mp_alpha_step *lo = k > 0 ? s - 1 : NULL, *hi = k + 1 < r->nalpha ? s + 1 : NULL;
            fprintf(stderr, "medialpart: warning: alpha %g is %.4f from a step of the robot count: %d robots for alpha "
                    "in (%.4f, %.4f]", a, r->stop_margin, s->robots, s->from, s->to);
            if (lo) fprintf(stderr, ", %d just below", lo->robots);
            if (hi) fprintf(stderr, ", %d just above", hi->robots);
            fputs(" (--alpha-curve shows them all)\n", stderr);
        }
    }
    if (!c->alpha_curve) return;
    printf("| alpha from (excl.) | alpha to (incl.) | robots | selected vertices |\n|---|---|---|---|\n");
    for (size_t k = 0; k < r->nalpha; k++) {
        const mp_alpha_step *s = &r->alpha_curve[k];
        printf("| %.4f | %.4f | %d | %zu |%s\n", s->from, s->to, s->robots, s->selected,
               s->from < a && a <= s->to ? " <- alpha" : "");
    }
}

void cli_bar_robots(int robots)
{
    fprintf(stderr, "\rmedialpart: %d robots suggested%30s\n", robots, "");
}

void cli_bar(int generation, int generations, double best)
{
    if (generations <= 0) return;
    int w = 40, done = (int)((double)w * generation / generations);
    fprintf(stderr, "\rplacing [%.*s%*s] %3d/%d  objective %.4g", done, "========================================",
            w - done, "", generation, generations, best);
}

void cli_progress(void *user, const mp_progress *p)
{
    (void)user;
    if (p->stage == MP_STAGE_SELECT) cli_bar_robots(p->partial->robots);
    if (p->stage == MP_STAGE_PLACE) cli_bar(p->generation, p->generations, p->best);
}

void cli_layer_name(const char *file, char *name, size_t n)
{
    const char *base = strrchr(file, '/') ? strrchr(file, '/') + 1 : file;
    size_t len = strlen(base);
    snprintf(name, n, "%.*s", (int)(len > 5 ? len - 5 : len), base);
}

int cli_write_geojson(const char *path, const mp_result *r)
{
    json_t *g = mp_proto_result_geojson(r);
    char *text = g ? mp_proto_dump(g) : NULL;
    json_decref(g);
    int rc = !text ? cli_fail(MP_ENOMEM, "%s", "out of memory writing the GeoJSON")
             : cli_write_atomic(path, NULL, NULL, text) ? cli_fail(MP_EPARAM, "cannot write '%s'", path)
                                                         : 0;
    free(text);
    return rc;
}



