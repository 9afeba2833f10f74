/*
 * helpers.h - shared helpers of the unit tests and the benchmark: loading
 * corpus layers, building internal stages, listing the corpus.
 */
#ifndef MP_TEST_HELPERS_H
#define MP_TEST_HELPERS_H

#include <stddef.h>

#include "layer.h"
#include "medialpart.h"
#include "validate.h"

/* Directory of the shared corpus ($CORPUS, default ../shared/corpus). */
const char *th_corpus(void);

/* Loads a layer file (path relative to the corpus unless it starts with
 * '/' or '.'); NULL if it is invalid.  A missing file is a missing
 * fixture: the run stops with a message naming it (exit 1). */
mp_proto_layer *th_load(const char *name);

/* 1 if the layer file is there (for fixtures that only add cases, such as
 * the paper's sections). */
int th_exists(const char *name);

/* Loads and validates; NULL on failure. */
mp__layer *th_layer(const char *name);

/* Builds a layer from one ring given as x0,y0,x1,y1,... */
mp__layer *th_ring_layer(const double *xy, size_t n);

/* The stages up to the MAT of a corpus layer, built with the given sample
 * count and prune angle; th_release frees them.  Any failure aborts the
 * test run (these are fixtures). */
typedef struct th_built {
    mp__layer *l;
    struct mp__bindex *bi;
    struct mp__samples *s;
    struct mp__mat *m;
} th_built;

th_built th_build(const char *file, size_t samples, double prune);

/* The same for a layer the tests own (tests/data/layers/NAME). */
th_built th_build_owned(const char *name, size_t samples, double prune);

/* Path of an owned layer: "./tests/data/layers/NAME" (static storage,
 * valid until the next call). */
const char *th_owned(const char *name);

/* The owned layers (tests/data/layers/ *.json), names only, sorted,
 * NULL-terminated, static storage. */
const char *const *th_owned_files(void);
void th_release(th_built *b);

/* Corpus files: names relative to the corpus ("syn_H.json",
 * "paper/benchy.json"), NULL-terminated, static storage.  paper/ files
 * are listed only when that folder exists. */
const char *const *th_corpus_files(void);

/* 1 if the paper folder is present. */
int th_have_paper(void);

#endif
