/*
 * queue.c - bounded FIFO of jobs (queue.h).
 */
#include "queue.h"

#include <pthread.h>
#include <stdlib.h>

struct mp_queue {
    pthread_mutex_t mu;
    pthread_cond_t nonempty;
    mp_job *head, *tail;
    size_t len, cap;
    int closed;
};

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
    mp_job *j = q->head;
    if (j) {
        q->head = j->qnext;
        if (!q->head) q->tail = NULL;
        q->len--;
        j->qnext = NULL;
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
