/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * mesh_3mf.h - 3MF files (the format PrusaSlicer, Cura and Bambu Studio
 * write) read into a triangle soup (core mesh; internal to the core:
 * mesh.c's reader for "3mf").
 *
 * A 3MF is a zip (unzip.h) whose root model part (_rels/.rels names it;
 * 3D/3dmodel.model by default) is XML of the 3MF core specification:
 * objects holding a mesh (vertices, triangles) or components (other
 * objects, each by its transform), and build items placing objects.  The
 * model is read as it inflates (memory does not grow with the XML, only
 * with the vertices and triangles kept), and every budget is checked as
 * data grows, never after:
 *   - vertices and triangles parsed: lim->max_vertices, lim->max_triangles;
 *   - the XML's inflated bytes: MP_3MF_XML_PER_ITEM per vertex and
 *     triangle allowed (a model of nothing but whitespace stops there);
 *   - the expansion of components and build items: its triangle and vertex
 *     counts are computed from the objects' counts before anything is
 *     copied, and refused MP_ETOOLARGE when over the limits (a 1 KB file
 *     of nested components asking for 10^9 triangles costs nothing);
 *   - objects, components and build items: each at most as many as the
 *     triangle limit; objects are found by id in sorted order (two with
 *     one id are refused);
 *   - components nest at most MP_3MF_DEPTH levels, and may not cycle;
 *   - a tag is at most MP_3MF_TAG_MAX bytes; a DOCTYPE (entities) is
 *     refused.
 * The unit the model declares comes back as mm per unit.  Extensions'
 * elements (materials, beam lattices, ...) are skipped; the production
 * extension's components in other parts (p:path) are refused by name.
 */
#ifndef MP_MESH_3MF_H
#define MP_MESH_3MF_H

#include <stddef.h>

#include "mesh.h"

#define MP_3MF_DEPTH 16
#define MP_3MF_TAG_MAX (64u << 10)
#define MP_3MF_XML_PER_ITEM 256

/* The soup of a 3MF file of len bytes: *xyz (3 per vertex) and *tri (3
 * per triangle), malloc'ed, the caller frees them; *objects the mesh
 * objects placed.  MP_OK; MP_EMESH (not a 3MF, or malformed: err says
 * where); MP_ETOOLARGE (a budget of lim crossed: err names it); MP_ENOMEM;
 * MP_ECANCELED / MP_EDEADLINE (lim->ctx asked to stop). */
int mp__mesh_3mf_read(const void *data, size_t len, const mp_mesh_limits *lim, double **xyz, size_t *nv, size_t **tri,
                      size_t *nt, double *mm_per_unit, size_t *objects, mp_error *err);

#endif
