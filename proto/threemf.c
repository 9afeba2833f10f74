/*
 * threemf.c - solids as a 3MF package (threemf.h).
 *
 * Written here rather than by lib3mf: Debian's lib3mf 1.8 ends the
 * process (std::terminate) when an allocation fails while it zips a
 * package - a destructor of its zip writer throws while the bad_alloc
 * unwinds (found by test_oom) - and it stamps random UUIDs.  The model is
 * the core specification's minimum, which PrusaSlicer, lib3mf and the
 * core's own reader (core/mesh_3mf.c) read.  The model's text is
 * measured first, then written into one buffer of that size.
 */
#include "threemf.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#include "archive.h"

static const char content_types[] =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    "<Types xmlns=\"http://schemas.openxmlformats.org/package/2006/content-types\">"
    "<Default Extension=\"rels\" ContentType=\"application/vnd.openxmlformats-package.relationships+xml\"/>"
    "<Default Extension=\"model\" ContentType=\"application/vnd.ms-package.3dmanufacturing-3dmodel+xml\"/></Types>\n";

static const char rels[] =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    "<Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">"
    "<Relationship Target=\"/3D/3dmodel.model\" Id=\"rel0\" "
    "Type=\"http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel\"/></Relationships>\n";

/* Appends to t (NULL: only counts) at *at, cap bytes in all. */
static void put(char *t, size_t *at, size_t cap, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int k = vsnprintf(t ? t + *at : NULL, t ? cap - *at : 0, fmt, ap);
    va_end(ap);
    *at += k > 0 ? (size_t)k : 0;
}

/* The model part into t (NULL: its length counted): every solid an
 * object (ids from 1), then the build.  Returns its length. */
static size_t write_model(char *t, size_t cap, const mp_solid *s, size_t n)
{
    size_t at = 0;
    put(t, &at, cap, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<model unit=\"millimeter\" xml:lang=\"en-US\" "
                     "xmlns=\"http://schemas.microsoft.com/3dmanufacturing/core/2015/02\">\n"
                     " <metadata name=\"Application\">medialpart %s</metadata>\n <resources>\n", MP_VERSION);
    for (size_t k = 0; k < n; k++) {
        put(t, &at, cap, "  <object id=\"%zu\" name=\"robot %zu\" type=\"model\">\n   <mesh>\n    <vertices>\n", k + 1,
            s[k].robot);
        for (size_t i = 0; i < s[k].nv; i++)
            put(t, &at, cap, "     <vertex x=\"%.6f\" y=\"%.6f\" z=\"%.6f\"/>\n", s[k].xyz[3 * i], s[k].xyz[3 * i + 1],
                s[k].xyz[3 * i + 2]);
        put(t, &at, cap, "    </vertices>\n    <triangles>\n");
        for (size_t i = 0; i < s[k].nt; i++)
            put(t, &at, cap, "     <triangle v1=\"%zu\" v2=\"%zu\" v3=\"%zu\"/>\n", s[k].tri[3 * i], s[k].tri[3 * i + 1],
                s[k].tri[3 * i + 2]);
        put(t, &at, cap, "    </triangles>\n   </mesh>\n  </object>\n");
    }
    put(t, &at, cap, " </resources>\n <build>\n");
    for (size_t k = 0; k < n; k++) put(t, &at, cap, "  <item objectid=\"%zu\"/>\n", k + 1);
    put(t, &at, cap, " </build>\n</model>\n");
    return at;
}

int mp_proto_3mf(const mp_solid *s, size_t n, char **out, size_t *len, mp_error *err)
{
    size_t mlen = write_model(NULL, 0, s, n);
    char *model = malloc(mlen + 1);
    *out = NULL, *len = 0;
    if (!model) return mp_error_set(err, MP_ENOMEM, "out of memory writing the 3MF model (%zu bytes)", mlen);
    write_model(model, mlen + 1, s, n);
    mp_proto_file files[] = {{"[Content_Types].xml", content_types, sizeof content_types - 1},
                             {"_rels/.rels", rels, sizeof rels - 1},
                             {"3D/3dmodel.model", model, mlen}};
    int rc = mp_proto_archive(files, 3, out, len, err);
    free(model);
    return rc;
}
