/*
 * jsonscan.c - raw JSON text scanned for one member (jsonscan.h).
 */
#include "jsonscan.h"

#include <string.h>

/* The end of the string token starting at text[i] == '"' (the index past
 * its closing quote), or len when it does not close. */
static size_t string_end(const char *text, size_t len, size_t i)
{
    for (size_t k = i + 1; k < len; k++) {
        if (text[k] == '\\') k++;
        else if (text[k] == '"') return k + 1;
    }
    return len;
}

static void longer(mp_proto_scan *out, size_t n, size_t at)
{
    if (n > out->longest) out->longest = n, out->longest_at = at;
}

int mp_proto_scan_member(const char *text, size_t len, const char *key, mp_proto_scan *out)
{
    memset(out, 0, sizeof *out);
    size_t klen = strlen(key), depth = 0, run = 0;
    int object = -1, want_key = 0, matched = 0; /* at depth 1: the next string is a key; the last key was `key` */
    for (size_t i = 0; i < len; i++) {
        char c = text[i];
        int bare = !strchr(" \t\r\n\"{}[],:", c) && c;
        if (bare) { /* numbers and literals: jansson keeps a token whole too */
            run++;
            longer(out, run, i + 1 - run);
            if (depth == 1) matched = 0;
            if (object < 0) object = 0;
            continue;
        }
        run = 0;
        if (object < 0 && !strchr(" \t\r\n", c)) object = c == '{';
        if (c == '"') {
            size_t e = string_end(text, len, i), n = e - i - 1;
            if (depth == 1 && want_key) {
                matched = n >= 1 && n - 1 == klen && !memcmp(text + i + 1, key, klen);
                want_key = 0;
            } else if (depth == 1 && matched && !out->found && e < len) {
                out->found = 1, out->at = i + 1, out->len = n - 1;
                matched = 0;
                i = e - 1;
                continue;
            }
            longer(out, n, i);
            i = e - 1;
        } else if (c == '{' || c == '[') {
            depth++;
            want_key = c == '{' && depth == 1;
        } else if (c == '}' || c == ']') {
            if (depth) depth--;
        } else if (c == ',' && depth == 1) {
            want_key = 1, matched = 0;
        }
    }
    return object == 1 ? 0 : -1;
}
