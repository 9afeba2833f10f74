/*
 * partsvg.c - part.svg, the picture of a plan (cli.h): active robots and
 * area along z, four layers' pictures at one scale with a scale bar, and
 * the team panel (the makespan curve, each robot's time per layer).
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

#define PICTURES 4 /* layers drawn */

/* One layer's picture (malloc'd SVG text) and its size in mm (the
 * viewBox's): 0, or -1. */
static int picture(const cli_job *j, const mp_result *r, char **svg, double *wmm, double *hmm)
{
    size_t len = 0;
    *svg = NULL;
    FILE *m = open_memstream(svg, &len);
    if (!m) return -1;
    int bad = mp_proto_svg_write(m, j->layer, r);
    bad |= fclose(m) != 0;
    const char *root = *svg ? strstr(*svg, "<svg") : NULL, *vb = root ? strstr(root, "viewBox=\"") : NULL;
    if (bad || !vb || sscanf(vb, "viewBox=\"0 0 %lf %lf", wmm, hmm) != 2 || !(*wmm > 0) || !(*hmm > 0)) {
        free(*svg), *svg = NULL;
        return -1;
    }
    return 0;
}

/* The decimals z needs for every layer's height to show as cut (the
 * layer height's precision: 0.1 for 0.2 mm layers from 0.1, 0.025 ...). */
static int z_places(const cli_job *jobs, size_t n)
{
    for (int d = 0; d < 6; d++) {
        double q = pow(10, d);
        int ok = 1;
        for (size_t k = 0; ok && k < n; k++) ok = !jobs[k].has_z || fabs(jobs[k].z * q - round(jobs[k].z * q)) < 1e-6;
        if (ok) return d;
    }
    return 6;
}

/* The pictured layers in a row of boxes w x h from (x0, y), all at one
 * scale (px per mm: the one that fits them all), each captioned, and a
 * scale bar of a round length under them. */
static void pictures(FILE *f, const mp_plan *p, const cli_job *jobs, size_t n, double x0, double y, double w, double h)
{
    char *svg[PICTURES] = {NULL};
    double wmm[PICTURES], hmm[PICTURES], s = HUGE_VAL;
    size_t at[PICTURES], m = 0;
    for (size_t k = 0; k < n && m < PICTURES; k++)
        if (mp_plan_result(p, k) && jobs[k].picture && jobs[k].layer &&
            !picture(&jobs[k], mp_plan_result(p, k), &svg[m], &wmm[m], &hmm[m]))
            s = fmin(s, fmin(w / wmm[m], (h - 22) / hmm[m])), at[m++] = k;
    int places = z_places(jobs, n);
    for (size_t i = 0; i < m; i++) {
        double x = x0 + (w + 10) * (double)i;
        fprintf(f, "<g transform=\"translate(%.1f %.1f) scale(%.5f)\">\n%s</g>\n", x, y, s * wmm[i] / 800,
                strstr(svg[i], "<svg"));
        fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" font-size=\"13\">z = %.*f mm: %d robots</text>\n", x, y + h - 4, places,
                jobs[at[i]].z, mp_plan_result(p, at[i])->robots);
        free(svg[i]);
    }
    if (!m || !isfinite(s)) return;
    double len = pow(10, floor(log10(w / 3 / s))); /* (the round length nearest a third of a box: 1, 2 or 5 x 10^k) */
    if (len * 5 * s <= w / 2) len *= 5;
    else if (len * 2 * s <= w / 2) len *= 2;
    fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#000\" stroke-width=\"3\"/>\n"
               "<text x=\"%.1f\" y=\"%.1f\" font-size=\"12\">%g mm (every layer above at this scale)</text>\n",
            x0, y + h + 8, x0 + len * s, y + h + 8, x0 + len * s + 8, y + h + 12, len);
}

/* part.svg's team panel (below the layers): the makespan curve (team size
 * -> hours, the team marked) and each robot's print time per layer (a row
 * per robot id, darker = longer; blank = idle). */
static void team_svg(FILE *f, const mp_plan *p, size_t n)
{
    mp_plan_figures fig, *pl = &fig;
    mp_plan_figures_of(p, &fig);
    const double X0 = 60, X1 = 400, Y0 = 690, Y1 = 870, R0 = 480, R1 = 860;
    double top = 0, tmax = 0;
    for (int m = 1; pl->curve && m <= pl->most; m++)
        if (isfinite(pl->curve[m - 1])) top = fmax(top, pl->curve[m - 1]); /* (a team that cannot plan it: no point) */
    if (!(top > 0)) top = 1;
    char why[160];
    if (pl->sampled) snprintf(why, sizeof why, "each size planned, schedules and all, on %zu layers, scaled", pl->sampled);
    else snprintf(why, sizeof why, "modelled from the first pass's plans");
    fprintf(f, "<text x=\"%.0f\" y=\"%.0f\" font-size=\"14\">team: %d robots (%s; the rule recommends %d)</text>\n"
               "<text x=\"%.0f\" y=\"%.0f\" font-size=\"12\">the part's print time by team size:</text>\n"
               "<text x=\"%.0f\" y=\"%.0f\" font-size=\"12\">%s</text>\n", X0, Y0 - 44, pl->team, pl->source,
            pl->recommended, X0, Y0 - 26, X0, Y0 - 10, why);
    fprintf(f, "<rect x=\"%.0f\" y=\"%.0f\" width=\"%.0f\" height=\"%.0f\" fill=\"none\" stroke=\"#999\"/>\n<polyline "
               "fill=\"none\" stroke=\"#1f5fbf\" stroke-width=\"2\" points=\"", X0, Y0, X1 - X0, Y1 - Y0);
    for (int m = 1; pl->curve && m <= pl->most; m++)
        if (isfinite(pl->curve[m - 1]))
            fprintf(f, "%.1f,%.1f ", X0 + (X1 - X0) * (m - 1) / fmax(1, pl->most - 1), Y1 - (Y1 - Y0) * pl->curve[m - 1] / top);
    fprintf(f, "\"/>\n");
    if (pl->curve && pl->team >= 1 && pl->team <= pl->most) {
        double x = X0 + (X1 - X0) * (pl->team - 1) / fmax(1, pl->most - 1);
        fprintf(f, "<line x1=\"%.1f\" y1=\"%.0f\" x2=\"%.1f\" y2=\"%.0f\" stroke=\"#c0392b\"/>\n<text x=\"%.1f\" y=\"%.0f\" "
                   "font-size=\"12\" fill=\"#c0392b\">%d robots: %.2f h on the curve</text>\n<text x=\"%.1f\" y=\"%.0f\" "
                   "font-size=\"12\" fill=\"#c0392b\">planned (the plan line): %.0f s = %.2f h</text>\n", x, Y0, x, Y1, X0 + 6,
                Y1 - 24, pl->team, pl->curve[pl->team - 1] / 3600, X0 + 6, Y1 - 8, pl->makespan_s, pl->makespan_s / 3600);
    }
    fprintf(f, "<text x=\"%.0f\" y=\"%.0f\" font-size=\"12\">1 .. %d robots; 0 .. %.2f h</text>\n", X0, Y1 + 16,
            pl->most, top / 3600);
    for (size_t k = 0; k < n; k++)
        for (int q = 0; mp_plan_result(p, k) && q < mp_plan_result(p, k)->robots; q++)
            tmax = fmax(tmax, mp_plan_result(p, k)->cells[q].time_s);
    int ids = mp_plan_team(p) > 0 ? mp_plan_team(p) : 1;
    fprintf(f, "<text x=\"%.0f\" y=\"%.0f\" font-size=\"14\">each robot's print time per layer</text>\n<text "
               "x=\"%.0f\" y=\"%.0f\" font-size=\"12\">rows: robots 0..%d; columns: layers along z</text>\n<text x=\"%.0f\" "
               "y=\"%.0f\" font-size=\"12\">darker = longer (up to %.0f s); blank = idle</text>\n", R0, Y0 - 44, R0, Y0 - 26,
            ids - 1, R0, Y0 - 10, tmax);
    double cw = (R1 - R0) / (double)(n ? n : 1), rh = (Y1 - Y0) / ids;
    for (size_t k = 0; tmax > 0 && k < n; k++)
        for (int q = 0; mp_plan_result(p, k) && q < mp_plan_result(p, k)->robots; q++) {
            const mp_cell *c = &mp_plan_result(p, k)->cells[q];
            if ((int)c->robot >= ids) continue;
            fprintf(f, "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"#1f5fbf\" fill-opacity=\"%.3f\"/>\n",
                    R0 + cw * (double)k, Y0 + rh * (double)c->robot, cw, rh, 0.1 + 0.9 * c->time_s / tmax);
        }
}

/* part.svg: robots and area along z, and a few layers. */
int cli_part_svg(const char *path, const mp_plan *p, cli_job *jobs, size_t n)
{
    FILE *f = fopen(path, "w");
    if (!f) return 1;
    double zlo = HUGE_VAL, zhi = -HUGE_VAL, amax = 0;
    int rmax = 1;
    for (size_t k = 0; k < n; k++)
        if (jobs[k].has_z) {
            zlo = fmin(zlo, jobs[k].z), zhi = fmax(zhi, jobs[k].z), amax = fmax(amax, jobs[k].area);
            if (mp_plan_result(p, k) && mp_plan_result(p, k)->robots > rmax) rmax = mp_plan_result(p, k)->robots;
        }
    if (!(zhi > zlo)) zlo -= 0.5, zhi += 0.5;
    if (!(amax > 0)) amax = 1;
    const double W = 900, X0 = 60, X1 = 840, Y0 = 40, Y1 = 260;
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" "
               "height=\"910\" viewBox=\"0 0 %.0f 910\" font-family=\"sans-serif\">\n<rect width=\"100%%\" height=\"100%%\" "
               "fill=\"white\"/>\n", W, W);
    fprintf(f, "<text x=\"%.0f\" y=\"24\" font-size=\"15\">active robots (blue, 0..%d) and layer area (grey, 0..%.4g "
               "mm&#178;) along z (%g..%g mm)</text>\n", X0, rmax, amax, zlo, zhi);
    fprintf(f, "<rect x=\"%.0f\" y=\"%.0f\" width=\"%.0f\" height=\"%.0f\" fill=\"none\" stroke=\"#999\"/>\n", X0, Y0,
            X1 - X0, Y1 - Y0);
    for (int pass = 0; pass < 2; pass++) {
        fprintf(f, "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"2\" points=\"", pass ? "#1f5fbf" : "#aaa");
        for (size_t k = 0; k < n; k++) {
            if (!jobs[k].has_z) continue;
            double v = pass ? (mp_plan_result(p, k) ? mp_plan_result(p, k)->robots : 0) / (double)rmax : jobs[k].area / amax;
            fprintf(f, "%.1f,%.1f ", X0 + (X1 - X0) * (jobs[k].z - zlo) / (zhi - zlo), Y1 - (Y1 - Y0) * v);
        }
        fprintf(f, "\"/>\n");
    }
    pictures(f, p, jobs, n, 20, 290, 210, 300);
    team_svg(f, p, n);
    fprintf(f, "</svg>\n");
    return fclose(f) != 0;
}

/* The pictures: four layers with polygons, evenly spaced. */
void cli_part_choose_pictures(cli_job *jobs, size_t n)
{
    size_t with = 0;
    for (size_t k = 0; k < n; k++) with += jobs[k].layer && jobs[k].layer->npolys;
    for (size_t q = 0, seen = 0; q < n; q++)
        if (jobs[q].layer && jobs[q].layer->npolys) {
            for (size_t p = 0; p < PICTURES; p++)
                if (seen == (with * (2 * p + 1)) / (2 * PICTURES)) jobs[q].picture = 1;
            seen++;
        }
}

/* The layers planned (in-process, or on c->server's farm), then written. */
