/*
 * exports.c - a plan's files besides the results (cli.h): --geojson (every
 * layer's cells, sites and vertices), --csv (a row per layer and robot)
 * and --3mf (the cells as solids).
 */
#define _POSIX_C_SOURCE 200809L
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "codes.h"
#include "jsonmem.h"
#include "layer.h"
#include "medialpart.h"
#include "plan.h"
#include "result.h"
#include "svg.h"

/* --geojson FILE: every layer's cells, sites and selected vertices in one
 * FeatureCollection, each feature with its layer's index and z. */
int cli_part_geojson(const char *path, const mp_plan *p, const cli_job *jobs, size_t n)
{
    json_t *all = json_array();
    for (size_t k = 0; all && k < n; k++) {
        if (!mp_plan_result(p, k)) continue;
        json_t *fc = mp_proto_result_geojson(mp_plan_result(p, k)), *f;
        size_t i;
        if (!fc) {
            json_decref(all);
            return 1;
        }
        json_array_foreach(json_object_get(fc, "features"), i, f) {
            json_t *pr = json_object_get(f, "properties");
            json_object_set_new(pr, "layer", json_integer((json_int_t)k));
            json_object_set_new(pr, "z", jobs[k].has_z ? json_real(jobs[k].z) : json_null());
            json_array_append(all, f);
        }
        json_decref(fc);
    }
    json_t *doc = all ? json_pack("{s:s,s:o}", "type", "FeatureCollection", "features", all) : NULL;
    char *text = doc ? mp_proto_dump(doc) : NULL;
    int bad = !text || cli_write_atomic(path, NULL, NULL, text);
    free(text);
    json_decref(doc);
    return bad;
}

/* --csv FILE: a row per layer and robot; start_s and end_s from the
 * part's start (each layer after the one below and the cell's wait), the
 * robot's first task's start and last task's end in the layer's schedule;
 * time_s its print time. */
int cli_part_csv(const char *path, const mp_plan *p, const cli_job *jobs, size_t n)
{
    size_t cap = 4096, len = 0;
    char *t = malloc(cap);
    int bad = !t;
    double at = 0;
    for (size_t k = 0; !bad && k <= n; k++) {
        const mp_result *r = k ? mp_plan_result(p, k - 1) : NULL;
        if (k && !r) continue;
        for (int c = 0; !bad && c < (k ? r->robots : 1); c++) {
            char row[400];
            if (!k) {
                snprintf(row, sizeof row, "layer,z,robot,area_mm2,toolpath_mm,travel_mm,time_s,start_s,end_s\n");
            } else {
                const mp_cell *cell = &r->cells[c];
                double s0 = HUGE_VAL, s1 = 0;
                for (size_t i = 0; i < r->schedule.ntasks; i++)
                    if (r->schedule.tasks[i].robot == cell->robot)
                        s0 = fmin(s0, r->schedule.tasks[i].start_s), s1 = fmax(s1, r->schedule.tasks[i].end_s);
                if (s0 == HUGE_VAL) s0 = 0, s1 = cell->time_s;
                snprintf(row, sizeof row, "%zu,%.9g,%zu,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", k - 1, jobs[k - 1].z, cell->robot,
                         cell->area, cell->toolpath_mm, cell->travel_mm, cell->time_s, at + s0, at + s1);
            }
            size_t m = strlen(row);
            if (len + m + 1 > cap) {
                char *u = realloc(t, cap = 2 * (len + m + 1));
                if (!u) bad = 1;
                else t = u;
            }
            if (!bad) memcpy(t + len, row, m + 1), len += m;
        }
        if (k) at += r->time_s + r->params.robot.wait; /* (as the plan's makespan counts the part) */
    }
    if (!bad) bad = cli_write_atomic(path, NULL, NULL, t);
    free(t);
    return bad;
}

/* --3mf FILE: the cells as solids (plan.h).  0 or the exit status. */
int cli_part_3mf(const char *path, const mp_plan *p)
{
    unsigned char *bytes;
    size_t len;
    mp_error err;
    if (mp_plan_3mf(p, &bytes, &len, &err) != MP_OK) return cli_fail(err.code, "--3mf: %s", err.msg);
    int bad = cli_write_bytes(path, bytes, len);
    free(bytes);
    return bad ? cli_fail(MP_EFILE, "cannot write '%s'", path) : 0;
}
