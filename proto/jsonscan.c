/*
 * jsonscan.c - raw JSON text scanned for one member (jsonscan.h).
 */
#include "jsonscan.h"

#include <string.h>

/* The end of the string token starting at text[i] == '"' (the index past
 * its closing quote), or 0 when it does not close. */
static size_t string_end(const char *text, size_t len, size_t i)
{
    for (size_t k = i + 1; k < len; k++) {
        if (text[k] == '\\') k++;
        else if (text[k] == '"') return k + 1;
    }
    return 0;
}

int mp_proto_scan_member(const char *text, size_t len, const char *key, mp_proto_scan *out)
{
    memset(out, 0, sizeof *out);
    size_t i = 0, klen = strlen(key), depth = 0;
    while (i < len && strchr(" \t\r\n", text[i])) i++;
    if (i == len || text[i] != '{') return -1;
    int want_key = 0, matched = 0; /* at depth 1: the next string is a key; the last key was `key` */
    for (; i < len; i++) {
        char c = text[i];
        if (c == '"') {
            size_t e = string_end(text, len, i);
            if (!e) return -1;
            size_t n = e - i - 2;
            if (depth == 1 && want_key) {
                matched = n == klen && !memcmp(text + i + 1, key, n);
                want_key = 0;
            } else if (depth == 1 && matched && !out->found) {
                out->found = 1, out->at = i + 1, out->len = n;
                matched = 0;
                i = e - 1;
                continue;
            }
            if (n > out->longest) out->longest = n, out->longest_at = i;
            i = e - 1;
        } else if (c == '{' || c == '[') {
            depth++;
            want_key = c == '{' && depth == 1;
        } else if (c == '}' || c == ']') {
            if (depth == 0) return -1;
            depth--;
        } else if (c == ',' && depth == 1) {
            want_key = 1, matched = 0;
        } else if (c == ':' && depth == 1) {
            /* the value follows: matched stays for a string value */
        } else if (depth == 1 && !strchr(" \t\r\n", c)) {
            matched = 0; /* a value that is not a string */
        }
    }
    return 0;
}
