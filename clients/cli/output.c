/*
 * output.c - what the command line reads and writes: files (at most
 * MAX_INPUT_BYTES, stdin as "-"), results written atomically, GeoJSON,
 * the alpha curve's table and warning, the progress bar.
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

#define MAX_INPUT_BYTES (64u << 20) /* 64 MiB */

char *cli_slurp(const char *path, size_t *len, int *code, char *why, size_t whylen)
{
    struct stat st;
    if (strcmp(path, "-") && stat(path, &st) == 0 && S_ISDIR(st.st_mode)) {
        *code = MP_EPARAM;
        snprintf(why, whylen, "'%s' is a folder, not a layer file: 'medialpart part %s' partitions every layer in it",
                 path, path);
        return NULL;
    }
    FILE *f = strcmp(path, "-") ? fopen(path, "rb") : stdin;
    char *buf = NULL;
    size_t cap = 0, n = 0;
    *code = MP_EFILE;
    if (!f) {
        snprintf(why, whylen, "cannot open '%s': %s", path, strerror(errno));
        return NULL;
    }
    for (;;) {
        if (n == cap) {
            cap = cap ? 2 * cap : 65536;
            char *b = realloc(buf, cap + 1);
            if (!b) {
                *code = MP_ENOMEM;
                snprintf(why, whylen, "out of memory reading '%s'", path);
                goto fail;
            }
            buf = b;
        }
        size_t k = fread(buf + n, 1, cap - n, f);
        n += k;
        if (n > MAX_INPUT_BYTES) {
            *code = MP_ETOOLARGE;
            snprintf(why, whylen, "'%s' is larger than %u bytes", path, MAX_INPUT_BYTES);
            goto fail;
        }
        if (k == 0) break;
    }
    if (ferror(f)) {
        snprintf(why, whylen, "cannot read '%s'", path);
        goto fail;
    }
    if (f != stdin) fclose(f);
    buf[n] = 0; /* the buffer has room for it: callers may treat it as a string */
    *len = n;
    return buf;
fail:
    if (f != stdin) fclose(f);
    free(buf);
    return NULL;
}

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

int cli_write_bytes(const char *path, const void *data, size_t len)
{
    char tmp[4096];
    snprintf(tmp, sizeof tmp, "%s.tmp%ld", path, (long)getpid());
    FILE *f = fopen(tmp, "wb");
    if (!f) return -1;
    int bad = fwrite(data, 1, len, f) != len;
    if (fclose(f) != 0 || bad || rename(tmp, path) != 0) {
        remove(tmp);
        return -1;
    }
    return 0;
}

int cli_write_atomic(const char *path, const mp_layer_in *layer, const mp_result *r, const char *text)
{
    char tmp[4096];
    snprintf(tmp, sizeof tmp, "%s.tmp%ld", path, (long)getpid());
    FILE *f = fopen(tmp, "wb");
    if (!f) return -1;
    int bad = text ? fputs(text, f) < 0 || fputc('\n', f) < 0 : mp_proto_svg_write(f, layer, r) != 0;
    if (fclose(f) != 0 || bad || rename(tmp, path) != 0) {
        remove(tmp);
        return -1;
    }
    return 0;
}

