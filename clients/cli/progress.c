/*
 * progress.c - a plan's progress on stderr (cli.h, cli_plan_progress):
 * its pass and how many of the pass's tasks are done, with the time left
 * at the pass's pace; in place on a terminal, else a line every
 * PROGRESS_EVERY_S seconds.  Ticks come from any executor's threads (the
 * in-process one, the farm's), under one mutex.
 */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "cli.h"

#define PROGRESS_EVERY_S 10 /* progress lines when stderr is not a terminal */

static double now_ms(void)
{
    return (double)mp_now_ns() / 1e6;
}

struct cli_plan_progress {
    const cli *c;
    pthread_mutex_t mu;
    int pass;             /* the pass shown */
    double pass_ms, last_ms;
};

cli_plan_progress *cli_plan_progress_new(const cli *c)
{
    cli_plan_progress *g = calloc(1, sizeof *g);
    if (!g) return NULL;
    g->c = c;
    pthread_mutex_init(&g->mu, NULL);
    g->pass = -1;
    return g;
}

void cli_plan_progress_free(cli_plan_progress *g)
{
    if (!g) return;
    if (!g->c->quiet && isatty(2) && g->pass >= 0) fputc('\n', stderr);
    pthread_mutex_destroy(&g->mu);
    free(g);
}

void cli_plan_tick(cli_plan_progress *g, const mp_plan *p, size_t batch_done)
{
    if (!g || g->c->quiet) return;
    int pass, passes;
    size_t done, total;
    mp_plan_where(p, &pass, &passes, &done, &total);
    done += batch_done;
    pthread_mutex_lock(&g->mu);
    double now = now_ms();
    if (pass != g->pass) g->pass = pass, g->pass_ms = now, g->last_ms = 0;
    int tty = isatty(2);
    if (tty || now - g->last_ms >= PROGRESS_EVERY_S * 1000.0 || done == total) {
        char left[48] = "";
        if (done > 0 && done < total)
            snprintf(left, sizeof left, ", ~%.0f s left", (now - g->pass_ms) / 1000 * (double)(total - done) / (double)done);
        char what[32];
        if (pass == 0) snprintf(what, sizeof what, "counting robots");
        else snprintf(what, sizeof what, "pass %d/%d", pass, passes);
        fprintf(stderr, tty ? "\r%s: layer %zu/%zu%s\033[K" : "%s: layer %zu/%zu%s\n", what, done, total, left);
        g->last_ms = now;
    }
    pthread_mutex_unlock(&g->mu);
}
