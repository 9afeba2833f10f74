/*
 * io.c - the command line's files and its one way to fail: a file read
 * whole (at most MAX_INPUT_BYTES, stdin as "-"), files written atomically
 * (PATH.tmpPID renamed), and cli_fail, which says the code and message on
 * stderr and gives the exit status (the error tables' column).
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"
#include "codes.h"
#include "svg.h"

#define MAX_INPUT_BYTES (64u << 20) /* 64 MiB */

int cli_fail(int code, const char *fmt, const char *arg)
{
    fprintf(stderr, "medialpart: %s: ", mp_proto_code_name(code));
    fprintf(stderr, fmt, arg);
    fputc('\n', stderr);
    return mp_proto_code_exit(code); /* (the tables' exit column) */
}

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

/* path written as path.tmpPID and renamed when whole, from text (and a
 * newline), else len bytes of data, else the layer's picture: 0 or -1. */
static int atomic(const char *path, const char *text, const void *data, size_t len, const mp_layer_in *layer,
                  const mp_result *r)
{
    char tmp[4096];
    snprintf(tmp, sizeof tmp, "%s.tmp%ld", path, (long)getpid());
    FILE *f = fopen(tmp, "wb");
    if (!f) return -1;
    int bad = text ? fputs(text, f) < 0 || fputc('\n', f) < 0
            : data ? fwrite(data, 1, len, f) != len
                   : mp_proto_svg_write(f, layer, r) != 0;
    if (fclose(f) != 0 || bad || rename(tmp, path) != 0) {
        remove(tmp);
        return -1;
    }
    return 0;
}

int cli_write_bytes(const char *path, const void *data, size_t len)
{
    return atomic(path, NULL, data ? data : "", len, NULL, NULL);
}

int cli_write_atomic(const char *path, const mp_layer_in *layer, const mp_result *r, const char *text)
{
    return atomic(path, text, NULL, 0, layer, r);
}
