/*
 * parser.c - the parser thread (parser.h).
 */
#include "parser.h"

#include <event2/event.h>
#include <stdio.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>


struct mp_parse {
    mp_parser *p;
    char *text;
    size_t len;
    mp_proto_limits lim;
    mp_parse_done done;
    void *user;
    int abandoned;           /* under p->mu */
    int rc;
    mp_proto_request *r;
    char id[MP_PROTO_MAX_ID + 1];
    mp_error err;
    mp_parse *next;
};

struct mp_parser {
    pthread_mutex_t mu;
    pthread_cond_t cv;
    pthread_t th;
    int stop;
    size_t pending;          /* bytes of text waiting or being parsed */
    mp_parse *in, **in_tail; /* to parse, oldest first */
    mp_parse *out, **out_tail; /* parsed, for the I/O thread */
    struct event *ready;
};

static void task_free(mp_parse *t)
{
    free(t->text);
    mp_proto_request_free(t->r);
    free(t);
}

static void *run(void *arg)
{
    mp_parser *p = arg;
    pthread_mutex_lock(&p->mu);
    for (;;) {
        while (!p->stop && !p->in) pthread_cond_wait(&p->cv, &p->mu);
        if (p->stop) break;
        mp_parse *t = p->in;
        if (!(p->in = t->next)) p->in_tail = &p->in;
        int skip = t->abandoned;
        pthread_mutex_unlock(&p->mu);
        if (!skip) t->rc = mp_proto_request_parse(t->text, t->len, &t->lim, &t->r, t->id, &t->err);
        free(t->text);
        t->text = NULL;
        pthread_mutex_lock(&p->mu);
        p->pending -= t->len;
        t->next = NULL;
        *p->out_tail = t;
        p->out_tail = &t->next;
        event_active(p->ready, EV_READ, 0);
    }
    pthread_mutex_unlock(&p->mu);
    return NULL;
}

/* On the I/O thread: hands every parsed request to its requester. */
static void on_ready(evutil_socket_t fd, short what, void *arg)
{
    (void)fd, (void)what;
    mp_parser *p = arg;
    pthread_mutex_lock(&p->mu);
    mp_parse *t = p->out;
    p->out = NULL, p->out_tail = &p->out;
    pthread_mutex_unlock(&p->mu);
    while (t) {
        mp_parse *next = t->next;
        if (!t->abandoned) {
            t->done(t->user, t->rc, t->r, t->id, &t->err);
            t->r = NULL; /* the callee's now */
        }
        task_free(t);
        t = next;
    }
}

mp_parser *mp_parser_new(struct event_base *base)
{
    mp_parser *p = calloc(1, sizeof *p);
    if (!p) return NULL;
    pthread_mutex_init(&p->mu, NULL);
    pthread_cond_init(&p->cv, NULL);
    p->in_tail = &p->in, p->out_tail = &p->out;
    p->ready = event_new(base, -1, 0, on_ready, p);
    if (!p->ready || pthread_create(&p->th, NULL, run, p) != 0) {
        if (p->ready) event_free(p->ready);
        pthread_mutex_destroy(&p->mu);
        pthread_cond_destroy(&p->cv);
        free(p);
        return NULL;
    }
    return p;
}

void mp_parser_free(mp_parser *p)
{
    if (!p) return;
    pthread_mutex_lock(&p->mu);
    p->stop = 1;
    pthread_cond_signal(&p->cv);
    pthread_mutex_unlock(&p->mu);
    pthread_join(p->th, NULL);
    for (mp_parse *lists[2] = {p->in, p->out}, **l = lists; l < lists + 2; l++)
        for (mp_parse *t = *l, *next; t; t = next) next = t->next, task_free(t);
    event_free(p->ready);
    pthread_mutex_destroy(&p->mu);
    pthread_cond_destroy(&p->cv);
    free(p);
}

mp_parse *mp_parser_submit(mp_parser *p, char *text, size_t len, const mp_proto_limits *lim, mp_parse_done done,
                           void *user)
{
    if (!p) return NULL;
    mp_parse *t = calloc(1, sizeof *t);
    if (!t) return NULL;
    t->p = p, t->text = text, t->len = len, t->lim = *lim, t->done = done, t->user = user;
    pthread_mutex_lock(&p->mu);
    if (p->pending + len > MP_PARSER_MAX_PENDING) {
        pthread_mutex_unlock(&p->mu);
        free(t); /* text stays the caller's */
        return NULL;
    }
    p->pending += len;
    *p->in_tail = t;
    p->in_tail = &t->next;
    pthread_cond_signal(&p->cv);
    pthread_mutex_unlock(&p->mu);
    return t;
}

void mp_parse_abandon(mp_parse *t)
{
    pthread_mutex_lock(&t->p->mu);
    t->abandoned = 1;
    pthread_mutex_unlock(&t->p->mu);
}
