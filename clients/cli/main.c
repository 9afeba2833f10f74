/*
 * main.c - the medialpart command: partition (one layer, in-process or on
 * a daemon) and part (part.c), dispatched from main.
 *
 *   medialpart partition LAYER.json [-o result.json] [--svg picture.svg] ...
 *
 * Exit status: 0 success, 2 bad input or parameters (message
 * "medialpart: CODE: message" on stderr, no output file written), 1
 * internal error: the error tables' exit column (codes.h).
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

static int partition(int argc, char **argv)
{
    cli c = {0};
    mp_params_init(&c.p);
    int rc = cli_parse(argc, argv, &c, 0);
    if (!rc) rc = cli_gcode_check(&c, 0);
    if (rc) return rc;
    if (c.server) return cli_remote_partition(&c);
    size_t len = 0;
    int code;
    char why[512];
    char *buf = cli_slurp(c.input, &len, &code, why, sizeof why);
    if (!buf) return cli_fail(code, "%s", why);
    const char *kind = mp_mesh_sniff(buf, len);
    if (kind) {
        free(buf);
        return cli_fail(MP_EGEOJSON, !strcmp(kind, "svg")
                                         ? "'%s' is an SVG picture, not a GeoJSON layer"
                                         : "'%s' is a mesh, not a GeoJSON layer: 'medialpart part MODEL --layer-height H' "
                                           "slices it and partitions every layer",
                        c.input);
    }
    mp_error err;
    mp_proto_layer *layer;
    code = mp_proto_layer_parse(buf, len, &layer, &err);
    free(buf);
    if (code != MP_OK) return cli_fail(code, "%s", err.msg);
    int want_mat = c.p.want_mat;
    if (c.svg) c.p.want_mat = 1; /* the picture draws the MAT */
    mp_ctx ctx = {0};
    ctx.max_work = c.max_work;
    if (!c.quiet && isatty(2)) ctx.progress = cli_progress;
    mp_result *r;
    code = mp_partition(mp_proto_layer_view(layer), &c.p, &ctx, &r, &err);
    if (ctx.progress) fputc('\n', stderr);
    mp_proto_incident(mp_proto_layer_view(layer), &c.p, &err);
    if (code != MP_OK) {
        mp_proto_layer_free(layer);
        return cli_fail(code, "%s", err.msg);
    }
    r->params.want_mat = want_mat;
    mp_mat_graph *g = r->graph;
    if (!want_mat) r->graph = NULL;
    json_t *doc = mp_proto_result_json(r, 0);
    char *text = doc ? mp_proto_dump(doc) : NULL;
    json_decref(doc);
    r->graph = g;
    rc = 0;
    if (!text) {
        rc = cli_fail(MP_ENOMEM, "%s", "out of memory writing the result");
    } else if (c.output && strcmp(c.output, "-")) {
        if (cli_write_atomic(c.output, NULL, r, text)) rc = cli_fail(MP_EPARAM, "cannot write '%s'", c.output);
    } else if (!c.alpha_curve && puts(text) < 0) {
        rc = 1;
    }
    if (!rc) cli_curve(&c, r);
    if (!rc && c.svg && cli_write_atomic(c.svg, mp_proto_layer_view(layer), r, NULL))
        rc = cli_fail(MP_EPARAM, "cannot write '%s'", c.svg);
    if (!rc && c.geojson) rc = cli_write_geojson(c.geojson, r);
    if (!rc && c.gcode) rc = cli_gcode_partition(&c, r, r->has_z ? r->z : c.p.robot.height);
    free(text);
    mp_result_free(r);
    mp_proto_layer_free(layer);
    return rc;
}

int main(int argc, char **argv)
{
    mp_proto_json_install(); /* out of memory reads as out_of_memory (jsonmem.h) */
    if (argc >= 2 && strcmp(argv[1], "partition") == 0) return partition(argc - 1, argv + 1);
    if (argc >= 2 && strcmp(argv[1], "part") == 0) return cli_part(argc - 1, argv + 1);
    if (argc >= 2 && strcmp(argv[1], "--version") == 0) {
        printf("medialpart %s\n", MP_VERSION);
        return 0;
    }
    if (argc >= 2 && strcmp(argv[1], "--parameters") == 0) {
        cli_print_parameters(stdout);
        return 0;
    }
    if (argc >= 2 && strcmp(argv[1], "--errors") == 0) {
        cli_print_errors(stdout);
        return 0;
    }
    if (argc >= 2 && (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0)) {
        cli_print_usage(stdout);
        return 0;
    }
    if (argc < 2) {
        cli_print_usage(stderr);
        return 2;
    }
    if (argv[1][0] == '-') {
        fprintf(stderr, "medialpart: invalid_parameter: '%s' before a command: options follow the command, as in "
                "'medialpart partition [options] LAYER.json' (medialpart --help)\n", argv[1]);
        return 2;
    }
    const char *near = mp_param_distance(argv[1], "partition") <= 2 ? "partition" : mp_param_distance(argv[1], "part") <= 1 ? "part" : NULL;
    if (near)
        fprintf(stderr, "medialpart: invalid_parameter: unknown command '%s' (did you mean '%s'?)\n", argv[1], near);
    else
        fprintf(stderr, "medialpart: invalid_parameter: '%s' is not a command: 'medialpart partition %s' partitions a "
                "layer, 'medialpart part %s' a whole part (medialpart --help)\n", argv[1], argv[1], argv[1]);
    return 2;
}

