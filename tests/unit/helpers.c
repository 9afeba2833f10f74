/*
 * helpers.c - test helpers (helpers.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "helpers.h"

#include "mat.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *th_corpus(void)
{
    const char *c = getenv("CORPUS");
    if (c && *c) return c;
    FILE *f = fopen("../shared/corpus/syn_L.json", "r"); /* the shared corpus when it is there, else ours */
    if (f) fclose(f);
    return f ? "../shared/corpus" : "tests/data/corpus";
}

static char *read_all(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)n + 1);
    if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        buf = NULL;
    }
    fclose(f);
    *len = (size_t)n;
    return buf;
}

static void resolve(const char *name, char *path, size_t n)
{
    if (name[0] == '/' || name[0] == '.')
        snprintf(path, n, "%s", name);
    else
        snprintf(path, n, "%s/%s", th_corpus(), name);
}

int th_exists(const char *name)
{
    char path[1024];
    resolve(name, path, sizeof path);
    FILE *f = fopen(path, "rb");
    if (f) fclose(f);
    return f != NULL;
}

mp_proto_layer *th_load(const char *name)
{
    char path[1024];
    resolve(name, path, sizeof path);
    size_t len;
    char *buf = read_all(path, &len);
    if (!buf) { /* a fixture that is not there: say which, and stop (never a crash further on) */
        fprintf(stderr, "test fixture missing: %s (CORPUS=%s; run from the repository's root)\n", path, th_corpus());
        exit(1);
    }
    mp_proto_layer *l = NULL;
    mp_error err;
    if (mp_proto_layer_parse(buf, len, &l, &err) != MP_OK) {
        fprintf(stderr, "%s: %s\n", path, err.msg);
        l = NULL;
    }
    free(buf);
    return l;
}

mp__layer *th_layer(const char *name)
{
    mp_proto_layer *p = th_load(name);
    if (!p) return NULL;
    mp__layer *l = NULL;
    mp_error err;
    if (mp__layer_build(mp_proto_layer_view(p), &l, &err) != MP_OK) fprintf(stderr, "%s: %s\n", name, err.msg);
    mp_proto_layer_free(p);
    return l;
}

mp__layer *th_ring_layer(const double *xy, size_t n)
{
    mp_pt *pts = malloc(sizeof *pts * n);
    for (size_t i = 0; i < n; i++) pts[i] = (mp_pt){xy[2 * i], xy[2 * i + 1]};
    mp_ring_in ring = {pts, n};
    mp_polygon_in poly = {&ring, 1};
    mp_layer_in in = {&poly, 1, 0, 0};
    mp__layer *l = NULL;
    mp_error err;
    mp__layer_build(&in, &l, &err);
    free(pts);
    return l;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Appends the *.json files of root/dir (prefixed) to the list. */
static void scan_in(const char *root, const char *dir, const char *prefix, char **list, size_t *n, size_t cap)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", root, dir);
    DIR *d = opendir(path);
    if (!d) return;
    struct dirent *e;
    while ((e = readdir(d)) && *n + 1 < cap) {
        size_t len = strlen(e->d_name);
        if (len < 6 || strcmp(e->d_name + len - 5, ".json")) continue;
        char *s = malloc(strlen(prefix) + len + 1);
        sprintf(s, "%s%s", prefix, e->d_name);
        list[(*n)++] = s;
    }
    closedir(d);
}

static void scan(const char *dir, const char *prefix, char **list, size_t *n, size_t cap)
{
    scan_in(th_corpus(), dir, prefix, list, n, cap);
}

#define TH_OWNED_DIR "./tests/data/layers"

const char *th_owned(const char *name)
{
    static char path[1024];
    snprintf(path, sizeof path, "%s/%s", TH_OWNED_DIR, name);
    return path;
}

const char *const *th_owned_files(void)
{
    static char *list[256];
    static size_t n;
    if (n == 0) {
        scan_in(TH_OWNED_DIR, "", "", list, &n, 256);
        qsort(list, n, sizeof *list, cmp_str);
        list[n] = NULL;
        if (n == 0) {
            fprintf(stderr, "no test layers in %s (run the tests from the repository's top folder)\n", TH_OWNED_DIR);
            exit(1);
        }
    }
    return (const char *const *)list;
}

th_built th_build_owned(const char *name, size_t samples, double prune)
{
    return th_build(th_owned(name), samples, prune);
}

const char *const *th_corpus_files(void)
{
    static char *list[256];
    static size_t n;
    if (n == 0) {
        scan("", "", list, &n, 256);
        qsort(list, n, sizeof *list, cmp_str);
        size_t m = n;
        scan("paper", "paper/", list, &n, 256);
        qsort(list + m, n - m, sizeof *list, cmp_str);
        list[n] = NULL;
    }
    return (const char *const *)list;
}

int th_have_paper(void)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/paper", th_corpus());
    DIR *d = opendir(path);
    if (d) closedir(d);
    return d != NULL;
}

th_built th_build(const char *file, size_t samples, double prune)
{
    th_built b = {th_layer(file), NULL, NULL, NULL};
    mp_error err;
    if (!b.l || mp__bindex_build(b.l, &b.bi) != MP_OK || mp__samples_build(b.l, samples, 0, &b.s, &err) != MP_OK ||
        mp__mat_build(b.l, b.bi, b.s, prune, NULL, &b.m, &err) != MP_OK) {
        fprintf(stderr, "fixture %s could not be built\n", file);
        exit(1);
    }
    return b;
}

void th_release(th_built *b)
{
    mp__mat_free(b->m);
    mp__samples_free(b->s);
    mp__bindex_free(b->bi);
    mp__layer_free(b->l);
}
