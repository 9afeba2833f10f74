/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * mesh.h - whole parts: a mesh read from STL (binary or ASCII), OBJ or OFF
 * and cut into printing layers (core mesh; CGAL behind geom.h).
 *
 * A layer is the cut of the mesh by the plane axis = z: the cut's closed
 * loops become rings, nested by containment (even depth: an outer ring,
 * odd depth: a hole of the ring around it), so one layer can hold several
 * regions with holes.  Loops whose area is under MP_MESH_SLIVER times the
 * layer's bounding-box area, or with fewer than 3 distinct points, are
 * numerical noise (a plane through a vertex or along a face) and are
 * dropped; the slice counts them.  In a loop, points within MP_MESH_SNAP
 * times the layer's bounding-box diagonal of the one before, and spikes
 * (a point whose two neighbours coincide), are removed first.
 *
 * Ownership: mp_mesh_read returns a mesh the caller frees with
 * mp_mesh_free; a slice owns its points and rings until mp_slice_clear.
 * A mesh may be sliced from several threads at once.
 */
#ifndef MP_MESH_H
#define MP_MESH_H

#include <stddef.h>

#include "medialpart.h"

#define MP_MAX_MESH_TRIANGLES 5000000
#define MP_MESH_SLIVER 1e-9
#define MP_MESH_SNAP 1e-9

enum { MP_AXIS_X = 0, MP_AXIS_Y = 1, MP_AXIS_Z = 2 };

typedef struct mp_mesh mp_mesh;

/* "stl", "obj", "off" or "3mf" (a zip holding 3D/3dmodel.model) when data
 * looks like that mesh format, "svg" for an SVG picture, else NULL (JSON,
 * or unknown). */
const char *mp_mesh_sniff(const void *data, size_t len);

/* Reads a mesh of len bytes; format "stl", "obj", "off" or NULL (sniffed).
 * MP_OK, or MP_EMESH (unreadable, no triangles; the message says which),
 * MP_EMESHOPEN (not closed: some edge has one triangle), MP_ETOOLARGE
 * (more than MP_MAX_MESH_TRIANGLES), MP_ENOMEM. */
int mp_mesh_read(const void *data, size_t len, const char *format, mp_mesh **out, mp_error *err);
void mp_mesh_free(mp_mesh *m);

/* What reading a mesh may cost, checked while the soup grows (never
 * after): triangles (a 3MF's components and build items expanded),
 * vertices (a 3MF's parsed, and its expanded), and ctx's cancel and
 * deadline.  Zeros are the defaults: MP_MAX_MESH_TRIANGLES, and as many
 * vertices as triangles. */
typedef struct mp_mesh_limits {
    size_t max_triangles;
    size_t max_vertices;
    const mp_ctx *ctx; /* may be NULL */
} mp_mesh_limits;

/* mp_mesh_read in two steps, so that a caller can check the triangles and
 * the extent (and so the layer count) before the costly part: read_soup
 * reads the triangles (codes as mp_mesh_read but MP_EMESHOPEN); prepare
 * builds the slicer (the mesh and its AABB tree; MP_EMESHOPEN when not
 * closed) and frees the soup.  Slicing needs a prepared mesh. */
int mp_mesh_read_soup(const void *data, size_t len, const char *format, mp_mesh **out, mp_error *err);
/* The same within lim (NULL: the defaults); MP_ETOOLARGE the moment a
 * budget is crossed, MP_ECANCELED / MP_EDEADLINE when lim->ctx says. */
int mp_mesh_read_soup_within(const void *data, size_t len, const char *format, const mp_mesh_limits *lim,
                             mp_mesh **out, mp_error *err);
int mp_mesh_prepare(mp_mesh *m, mp_error *err);

size_t mp_mesh_triangles(const mp_mesh *m);
/* The mesh's extent along axis, mm. */
void mp_mesh_range(const mp_mesh *m, int axis, double *lo, double *hi);

/* Units and placement, as slicers have them: a vertex v of the file
 * becomes scale x units_mm x R v, R the rotations about x, then y, then
 * z (degrees), then (center) the box is centred on 0 along the plane's
 * two axes and starts at 0 along the build axis. */
typedef struct mp_mesh_placement {
    double units_mm;   /* mm per file unit: 1 mm, 10 cm, 1000 m, 25.4 in (mp_mesh_units);
                          0 = the unit the file declares (3MF), else mm */
    double scale;      /* 1 */
    double rotate[3];  /* degrees */
    int center;
    int axis;          /* the build axis (MP_AXIS_*) */
} mp_mesh_placement;

/* mm per unit for "mm", "cm", "m", "in", "micron", "ft": 1, or 0 when
 * the name is none of them; and the name of mm per unit. */
int mp_mesh_units(const char *name, double *mm);
const char *mp_mesh_units_name(double mm);
/* mm per unit the file declares (a 3MF's unit), 1 for the others. */
double mp_mesh_file_units(const mp_mesh *m);
/* Places a mesh read by mp_mesh_read_soup (before mp_mesh_prepare).
 * MP_OK, or MP_EPARAM (units x scale outside (0, 1e6], an angle not
 * finite). */
int mp_mesh_place(mp_mesh *m, const mp_mesh_placement *p, mp_error *err);

/* Parts whose longest side is under MP_MESH_SMALL_PART mm or over
 * MP_MESH_LARGE_PART mm are probably in other units: the warning (in
 * buf), else NULL. */
#define MP_MESH_SMALL_PART 5.0
#define MP_MESH_LARGE_PART 5000.0
const char *mp_mesh_size_warning(const mp_mesh *m, char *buf, size_t n);

/* A cut left open is tried again this share of the mesh's extent away
 * (then 10 and 100 times that), above then below. */
#define MP_MESH_NUDGE 1e-9

/* One layer: layer is a view of the rings below (valid until the clear). */
typedef struct mp_slice {
    mp_layer_in layer;     /* npolys 0: the plane misses the mesh */
    double area;           /* mm^2, holes subtracted */
    size_t holes, dropped; /* holes; noise loops dropped */
    mp_polygon_in *polys;
    mp_ring_in *rings;
    mp_pt *pts;
    double cut_at;         /* the height cut: z, or z moved by a hair when
                              the plane through vertices left a polyline
                              open (mesh.c, MP_MESH_NUDGE) */
    size_t gaps_closed;    /* repair.h: gaps of an open cut joined */
    size_t open_dropped;   /* ... and open chains that could not close */
    int united;            /* its rings crossed: replaced by their union */
    double area_before;    /* united: the area before, mm^2 */
} mp_slice;

/* 1 when some edge of the mesh has one triangle: its cuts are closed by
 * joining their gaps (repair.h). */
int mp_mesh_open(const mp_mesh *m);

/* The layer at height z along axis (coordinates in the plane: y, z for x;
 * z, x for y; x, y for z).  MP_OK (possibly empty), MP_EMESHOPEN when the
 * cut does not close, MP_ENOMEM, MP_EGEOM; MP_ECANCELED / MP_EDEADLINE
 * when ctx (may be NULL) asks to stop: the repair and the nesting check
 * it as they go. */
int mp_mesh_slice(const mp_mesh *m, int axis, double z, const mp_ctx *ctx, mp_slice *out, mp_error *err);
void mp_slice_clear(mp_slice *s);

#endif
