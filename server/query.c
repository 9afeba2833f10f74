/*
 * query.c - a POST /v1/parts query string as the request's members
 * (query.h).
 */
#define _DEFAULT_SOURCE
#include "query.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static int hexval(int c)
{
    return c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
}

/* Percent-decodes s[0..n) ('+' is a space) into out (size m); -1 if bad. */
static int unescape(const char *s, size_t n, char *out, size_t m)
{
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        int c = (unsigned char)s[i];
        if (c == '%') {
            if (i + 2 >= n || hexval(s[i + 1]) < 0 || hexval(s[i + 2]) < 0) return -1;
            c = hexval(s[i + 1]) * 16 + hexval(s[i + 2]), i += 2;
        } else if (c == '+') {
            c = ' ';
        }
        if (k + 1 >= m || c == 0) return -1;
        out[k++] = (char)c;
    }
    out[k] = 0;
    return 0;
}

/* A query value as JSON: a number, true/false/null, else a string; NULL
 * for a number that is not finite (nan, inf) or out of memory. */
static json_t *query_value(const char *v)
{
    char *end;
    double d = strtod(v, &end);
    if (*v && !*end && end != v && !isfinite(d)) return NULL;
    if (*v && !*end && end != v) return d == (double)(long long)d && fabs(d) < 9e15 ? json_integer((json_int_t)d) : json_real(d);
    if (!strcmp(v, "true") || !strcmp(v, "false")) return json_boolean(!strcmp(v, "true"));
    if (!strcmp(v, "null")) return json_null();
    return json_string(v);
}

json_t *mp_query_mesh_args(const char *query, const char *content_type, char *why, size_t n)
{
    static const char *const top[] = {"id",     "layer_height", "first_z", "axis",  "publish", "output", "format",
                                      "z",      "svg",          "units",   "scale", "rotate",  "center", "gcode", "gcode_frame"};
    json_t *args = json_pack("{s:s,s:{}}", "op", "partition_mesh", "params");
    const char *ct = content_type;
    const char *fmt = !strncasecmp(ct, "model/stl", 9) ? "stl" : !strncasecmp(ct, "model/obj", 9) ? "obj"
                    : !strncasecmp(ct, "model/off", 9) || !strncasecmp(ct, "model/x-off", 11) ? "off"
                    : !strncasecmp(ct, "model/3mf", 9) || !strncasecmp(ct, "application/vnd.ms-package.3dmanufacturing", 42)
                        ? "3mf" : NULL;
    if (args && fmt) json_object_set_new(args, "mesh_format", json_string(fmt));
    for (const char *q = query; args && *q;) {
        size_t len = strcspn(q, "&"), eq = strcspn(q, "=");
        char key[64], val[512];
        if (eq > len) eq = len;
        if (unescape(q, eq, key, sizeof key) || unescape(q + (eq < len ? eq + 1 : eq), eq < len ? len - eq - 1 : 0, val, sizeof val)) {
            snprintf(why, n, "query: '%.*s' is not a valid key=value", (int)(len < 60 ? len : 60), q);
            json_decref(args);
            return NULL;
        }
        size_t t = 0;
        while (t < sizeof top / sizeof *top && strcmp(key, top[t])) t++;
        json_t *v = strcmp(key, "z") ? query_value(val) : json_array();
        for (char *p = val, *e; v && !strcmp(key, "z") && *p; p = *e ? e + 1 : e) { /* z=0.1,0.3,... */
            e = p + strcspn(p, ",");
            char c = *e;
            *e = 0;
            json_t *z = query_value(p);
            if (!z || json_array_append_new(v, z)) json_decref(v), v = NULL;
            *e = c;
        }
        if (!v) {
            snprintf(why, n, "query: %.60s=%.60s is not a finite number (or memory ran out)", key, val);
            json_decref(args);
            return NULL;
        }
        if (!strcmp(key, "format")) json_object_set_new(args, "mesh_format", v); /* ?format= names the mesh's */
        else if (!strcmp(key, "output")) json_object_set_new(args, "format", v);
        else if (t < sizeof top / sizeof *top) json_object_set_new(args, key, v);
        else json_object_set_new(json_object_get(args, "params"), key, v);
        q += len + (q[len] == '&');
    }
    if (!args) snprintf(why, n, "out of memory");
    return args;
}
