/*
 * queue.c - bounded job queue, fair between clients (queue.h).
 */
#include "queue.h"

#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>

/* A client (sink) and the pop that last served it. */
typedef struct turn {
    uint64_t sink, at;
} turn;

struct mp_queue {
    pthread_mutex_t mu;
    pthread_cond_t nonempty;
    mp_job *head, *tail;
    size_t len, cap;
    int closed;
    uint64_t pops;
    turn served[MP_QUEUE_CLIENTS];
};

/* The pop that last served sink (0: none remembered). */
static uint64_t last_served(const mp_queue *q, uint64_t sink)
{
    for (size_t k = 0; k < MP_QUEUE_CLIENTS; k++)
        if (q->served[k].at && q->served[k].sink == sink) return q->served[k].at;
    return 0;
}

/* Remembers that this pop serves sink (in its slot, or the stalest). */
static void serve(mp_queue *q, uint64_t sink)
{
    turn *t = &q->served[0];
    for (size_t k = 0; k < MP_QUEUE_CLIENTS; k++) {
        if (q->served[k].at && q->served[k].sink == sink) {
            t = &q->served[k];
            break;
        }
        if (q->served[k].at < t->at) t = &q->served[k];
    }
    *t = (turn){sink, ++q->pops};
}

/* The job to run next: the first of the client served longest ago (one
 * never served first; ties in queue order), among the first
 * MP_QUEUE_LOOK; *before gets the job ahead of it (NULL: the head). */
static mp_job *next_job(const mp_queue *q, mp_job **before)
{
    mp_job *best = NULL, *prev = NULL;
    uint64_t best_at = UINT64_MAX;
    size_t n = 0;
    *before = NULL;
    for (mp_job *j = q->head; j && n < MP_QUEUE_LOOK; prev = j, j = j->qnext, n++) {
        uint64_t at = last_served(q, j->sink);
        if (at < best_at) best = j, best_at = at, *before = prev;
        if (at == 0) break; /* a client not served lately: none comes before it */
    }
    return best;
}

mp_queue *mp_queue_create(size_t capacity)
{
    mp_queue *q = calloc(1, sizeof *q);
    if (!q) return NULL;
    pthread_mutex_init(&q->mu, NULL);
    pthread_cond_init(&q->nonempty, NULL);
    q->cap = capacity;
    return q;
}

void mp_queue_free(mp_queue *q)
{
    if (!q) return;
    pthread_mutex_destroy(&q->mu);
    pthread_cond_destroy(&q->nonempty);
    free(q);
}

int mp_queue_push(mp_queue *q, mp_job **jobs, size_t n, size_t *ahead)
{
    pthread_mutex_lock(&q->mu);
    if (q->closed || q->len + n > q->cap) {
        pthread_mutex_unlock(&q->mu);
        return -1;
    }
    *ahead = q->len;
    for (size_t k = 0; k < n; k++) {
        jobs[k]->qnext = NULL;
        if (q->tail) q->tail->qnext = jobs[k];
        else q->head = jobs[k];
        q->tail = jobs[k];
    }
    q->len += n;
    pthread_cond_broadcast(&q->nonempty);
    pthread_mutex_unlock(&q->mu);
    return 0;
}

mp_job *mp_queue_pop(mp_queue *q)
{
    pthread_mutex_lock(&q->mu);
    while (!q->head && !q->closed) pthread_cond_wait(&q->nonempty, &q->mu);
    mp_job *before, *j = next_job(q, &before);
    if (j) {
        if (before) before->qnext = j->qnext;
        else q->head = j->qnext;
        if (q->tail == j) q->tail = before;
        q->len--;
        j->qnext = NULL;
        serve(q, j->sink);
    }
    pthread_mutex_unlock(&q->mu);
    return j;
}

int mp_queue_remove(mp_queue *q, mp_job *j)
{
    int found = 0;
    pthread_mutex_lock(&q->mu);
    for (mp_job **p = &q->head, *prev = NULL; *p; prev = *p, p = &(*p)->qnext) {
        if (*p != j) continue;
        *p = j->qnext;
        if (q->tail == j) q->tail = prev;
        q->len--;
        found = 1;
        break;
    }
    pthread_mutex_unlock(&q->mu);
    return found;
}

mp_job *mp_queue_take_all(mp_queue *q)
{
    pthread_mutex_lock(&q->mu);
    mp_job *all = q->head;
    q->head = q->tail = NULL;
    q->len = 0;
    pthread_mutex_unlock(&q->mu);
    return all;
}

void mp_queue_close(mp_queue *q)
{
    pthread_mutex_lock(&q->mu);
    q->closed = 1;
    pthread_cond_broadcast(&q->nonempty);
    pthread_mutex_unlock(&q->mu);
}

size_t mp_queue_length(mp_queue *q)
{
    pthread_mutex_lock(&q->mu);
    size_t n = q->len;
    pthread_mutex_unlock(&q->mu);
    return n;
}

size_t mp_queue_capacity(const mp_queue *q)
{
    return q->cap;
}
