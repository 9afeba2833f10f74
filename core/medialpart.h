/*
 * medialpart.h - public API of the medialpart core library.
 *
 * medialpart splits one printing layer among the robots of a cooperative 3D
 * printing cell from the geometry of the layer itself (MedialPart): the
 * medial axis of the layer, approximated by the Voronoi diagram of boundary
 * samples, says how many robots the layer wants (greedy disk cover, robot
 * count = sum of the degrees of the chosen medial-axis vertices); a genetic
 * algorithm then places that many Voronoi sites on the boundary so that the
 * cells, clipped to the layer, have areas as equal as possible.
 *
 * Two words: a part is the whole object a cell prints (a mesh: many
 * layers); a region is one polygon of a layer (an outer ring and its
 * holes: one Polygon of a MultiPolygon).  The wire keeps version 1's
 * names, where "part" is a region: robots_by_part, a cell's and an
 * island's "part", within_parts, min_part_area, parts_overlap.
 *
 * The library is pure computation: no I/O, no threads, no global state.  It
 * is reentrant; everything per call travels in mp_params and mp_ctx.
 * Inputs are borrowed views; the result is owned by the caller and released
 * with mp_result_free().  Units: millimetres, square millimetres,
 * milliseconds.
 */
#ifndef MEDIALPART_H
#define MEDIALPART_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
#include <atomic>
typedef std::atomic<int> mp_atomic_int; /* the same object as C's atomic_int */
extern "C" {
#else
#include <stdatomic.h>
typedef atomic_int mp_atomic_int;
#endif

#define MP_VERSION "0.1.0"

/* Hard limits, checked before any geometry work. */
#define MP_MAX_VERTICES 100000  /* vertices in one layer, all rings */
#define MP_MAX_RINGS 10000      /* rings in one layer */
#define MP_MAX_COORD 1e7        /* |x|, |y| in mm */
#define MP_MAX_SAMPLES 200000   /* boundary samples */
#define MP_MAX_ROBOTS 256       /* robots (sites, cells) */
#define MP_MAX_POPULATION 4096
#define MP_MAX_GENERATIONS 100000

/* Error codes, one row each: X(enum, wire name, exit status, Modbus
 * register, HTTP status, description).  The wire name is stable and is
 * what the CLI prints and the daemon sends; the exit status is the CLI's
 * for it (2: the input or parameters, 1: the machine, the daemon or the
 * tool); the register is the number the Modbus bridge publishes for it
 * (register 7); the HTTP status the daemon answers with it (422: a request
 * well formed that the robots cannot do).  Fixed by the table, never by
 * the order of the enum; expanded once, into one array of rows
 * (errors.c). */
#define MP_ERRORS(X) \
    X(MP_OK, "ok", 0, 0, 200, "success") \
    X(MP_EPARAM, "invalid_parameter", 2, 1, 400, "a parameter is out of range") \
    X(MP_EJSON, "invalid_json", 2, 2, 400, "the input is not valid JSON") \
    X(MP_EGEOJSON, "invalid_geojson", 2, 3, 400, "the input is not a GeoJSON Polygon or MultiPolygon layer") \
    X(MP_ENONFINITE, "non_finite", 2, 4, 400, "a coordinate is not a finite number") \
    X(MP_ERANGE, "coordinate_out_of_range", 2, 5, 400, "a coordinate exceeds the limit") \
    X(MP_EFEWVERTS, "too_few_vertices", 2, 6, 400, "a ring has fewer than 3 distinct vertices") \
    X(MP_EZEROAREA, "zero_area", 2, 7, 400, "a ring encloses no area") \
    X(MP_ESELFX, "self_intersection", 2, 8, 400, "a ring intersects itself") \
    X(MP_ECROSS, "rings_cross", 2, 9, 400, "two rings cross or touch") \
    X(MP_EHOLEOUT, "hole_outside", 2, 10, 400, "a hole is not inside its outer ring") \
    X(MP_EHOLES, "holes_overlap", 2, 11, 400, "a hole lies inside another hole") \
    X(MP_EOVERLAP, "parts_overlap", 2, 12, 400, "two parts of a MultiPolygon overlap") \
    X(MP_ETOOLARGE, "too_large", 2, 13, 413, "the input exceeds a documented limit") \
    X(MP_ENOMEM, "out_of_memory", 1, 14, 503, "out of memory") \
    X(MP_ECANCELED, "canceled", 1, 15, 503, "the job was canceled") \
    X(MP_EDEADLINE, "deadline_exceeded", 1, 16, 504, "the job ran past its deadline") \
    X(MP_EGEOM, "geometry_failed", 1, 17, 500, "a geometric construction failed") \
    X(MP_EINTERNAL, "internal", 1, 18, 500, "internal error") \
    X(MP_ETHIN, "too_thin", 2, 19, 400, "the layer is too thin for its boundary sample spacing") \
    X(MP_EMESH, "invalid_mesh", 2, 20, 400, "the mesh cannot be read or has no triangles") \
    X(MP_EMESHOPEN, "mesh_not_closed", 2, 21, 400, "a layer of the mesh does not close, even repaired") \
    X(MP_EUNREACH, "unreachable", 2, 22, 422, "some of the layer is out of the robots' reach")

typedef enum mp_code {
#define MP__ENUM(e, name, exit, reg, http, text) e,
    MP_ERRORS(MP__ENUM)
#undef MP__ENUM
        MP__NCODES
} mp_code;

/* A row of an error table as the tables expand it (errors.c; the
 * protocol's too, proto/codes.c). */
typedef struct mp_code_row {
    const char *name, *text;
    unsigned char exit;
    unsigned short reg, http;
} mp_code_row;

/* The stable wire name of a code ("self_intersection"), or "unknown". */
const char *mp_code_name(int code);
/* A one-line English description of a code. */
const char *mp_strerror(int code);
/* The command line's exit status for a code (0 for MP_OK, 1 or 2), its
 * Modbus register number (255 when unknown) and its HTTP status (500 when
 * unknown). */
int mp_code_exit(int code);
int mp_code_register(int code);
int mp_code_http(int code);

/* An error: a code and a message naming where (ring, vertex, coordinates). */
typedef struct mp_error {
    int code;
    char msg[256];
} mp_error;

/* Sets err (if not NULL) to code with a printf-style message; returns code.
 * For layers built on the core (proto, server) to report in the same form. */
int mp_error_set(mp_error *err, int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;


typedef struct mp_pt {
    double x, y; /* mm */
} mp_pt;

/* A ring: n points, closing point optional, either orientation. Borrowed. */
typedef struct mp_ring_in {
    const mp_pt *pts;
    size_t n;
} mp_ring_in;

/* A polygon: rings[0] is the outer ring, the others are holes. Borrowed. */
typedef struct mp_polygon_in {
    const mp_ring_in *rings;
    size_t nrings;
} mp_polygon_in;

/* A layer: one or more polygons (a GeoJSON Polygon or MultiPolygon). */
typedef struct mp_layer_in {
    const mp_polygon_in *polys;
    size_t npolys;
    double z;  /* mm, meaningful when has_z */
    int has_z;
} mp_layer_in;

/* The robot model: a robot stands at its base (or, without bases, at its
 * site on the boundary), prints up to reach mm from there, lays lines
 * line mm wide at speed mm/s, travels at travel mm/s, walls each cell
 * with walls perimeters and fills the rest with lines line / infill mm
 * apart (robot.h says how the toolpath is measured).  A layer ends when
 * its slowest robot ends; wait s pass between layers (the part's
 * makespan).  The defaults (mp_params_init) are those of an FDM extruder
 * on a SCARA arm, as C3DP cells use. */
typedef struct mp_robot {
    double reach;   /* mm, MP_ROBOT_REACH; 0 = unlimited */
    double line;    /* mm, MP_ROBOT_LINE; (0, 100] */
    double height;  /* mm, MP_ROBOT_HEIGHT: the bead's height (the layer
                       height of a print); beads are laid line -
                       height (1 - pi/4) apart, as slicers space rounded
                       beads */
    double speed;   /* print speed, mm/s, MP_ROBOT_SPEED */
    double travel;  /* travel speed, mm/s, MP_ROBOT_TRAVEL */
    double seam_overlap; /* mm, MP_ROBOT_SEAM_OVERLAP: how far two robots'
                       beads overlap at a seam (the programs lay each
                       cell's walls and rows half of it nearer the seam) */
    double accel;   /* mm/s^2, MP_ROBOT_ACCEL: each move speeds up from and
                       slows down to MP_ROBOT_JERK mm/s (a trapezoid, as
                       PrusaSlicer's Marlin estimate); 0 = no acceleration */
    int walls;      /* perimeters per cell, MP_ROBOT_WALLS; [0, 100] */
    double infill;  /* infill density, (0, 1], MP_ROBOT_INFILL (solid) */
    double wait;    /* s between layers, MP_ROBOT_WAIT */
    double min_cell;/* mm^2, MP_ROBOT_MIN_CELL: the smallest cell worth a
                       robot; the selection's N is capped at the layer's
                       area over it (at least 1; a count given by robots
                       is kept).  0 = no cap */
    /* The body (a robot is an arm on a base, not a point): */
    double base_spacing; /* mm, MP_ROBOT_BASE_SPACING: the least distance
                       between two robots' bases (bases given are checked;
                       a part's planned bases keep it).  0 = none */
    double clearance;   /* mm, MP_ROBOT_CLEARANCE: the least distance
                       between the nozzles of two robots printing at the
                       same moment (the layer's schedule).  0 = none */
    double standoff;    /* mm, MP_ROBOT_STANDOFF: how far outside the part's
                       footprint a planned base stands */
    int mobile;         /* 1: robots move between layers (free positions on
                       every layer, no fixed bases); 0: fixed bases */
} mp_robot;

#define MP_ROBOT_REACH 300.0
#define MP_ROBOT_LINE 0.4
#define MP_SEAM_STAGGER 3.0 /* mm: well past the 1 mm within which a seam is taken as stacked on the one below */
#define MP_ROBOT_HEIGHT 0.2 /* half the line, PrusaSlicer's 0.2 mm profiles for a 0.4 mm nozzle */
#define MP_ROBOT_SPEED 40.0
#define MP_ROBOT_TRAVEL 150.0
#define MP_ROBOT_SEAM_OVERLAP 0.1 /* mm: PrusaSlicer's infill_overlap, 25 % of a 0.4 mm line */
#define MP_ROBOT_ACCEL 1500.0 /* PrusaSlicer 2.5's machine_max_acceleration_extruding (normal mode) */
#define MP_ROBOT_JERK 10.0    /* mm/s: its machine_max_jerk_x, the speed a move starts and ends at */
#define MP_ROBOT_WALLS 2
#define MP_ROBOT_INFILL 1.0
#define MP_ROBOT_WAIT 2.0
#define MP_ROBOT_MIN_CELL 25.0 /* 5 x 5 mm: about 12 lines of 0.4 mm across */
/* The body's defaults: a desktop 4-axis arm, Dobot's MG400 (its published
 * footprint is 190 x 190 mm): bases 190 mm across plus 10 mm between them,
 * standing clear of the part by half a base plus 5 mm; two print heads
 * (a hotend with its fan duct, about 50 mm across) a head apart. */
#define MP_ROBOT_BASE_SPACING 200.0
#define MP_ROBOT_CLEARANCE 50.0
#define MP_ROBOT_STANDOFF 100.0

/* Parameters; mp_params_init() sets the defaults of MP_PARAMS below. */
typedef struct mp_params {
    double alpha;        /* stop when f(v_k)/f(v_1) < alpha */
    int max_robots;      /* cap on N; 0 = no cap */
    int robots;          /* > 0: use this N, skip selection (robot-centric) */
    int samples;         /* total boundary samples (ignored if spacing) */
    double spacing;      /* mm between samples; 0 = use samples */
    int population;      /* GA population */
    int generations;     /* GA generations (max) */
    int stall;           /* stop after this many generations without gain */
    int refine;          /* 1 = local search along the boundary after the GA */
    double prune_angle;  /* degrees; ridges whose samples subtend less are
                            dropped as boundary noise (0 = keep all) */
    uint64_t seed;       /* drives the placement only, never N */
    int want_mat;        /* 1 = return the MAT graph in the result */
    int select_hull;     /* 1 = MAT and selection on the layer's convex hull
                            (a hint for slender layers); cells stay on the
                            layer.  0 = on the layer itself */
    double min_region_area; /* regions under this share of the layer's
                               area never get robots of their own: they
                               ride as islands with a robot of another
                               region (which regions get robots is chosen
                               for the least makespan, cells.h) */
    int balance;         /* MP_BALANCE_EXACT (the default: after the GA,
                            weights make every cell of a region the same
                            area), MP_BALANCE_TIME (the same, then the
                            robots' print times, walls and islands
                            included, made equal) or MP_BALANCE_GA (the
                            GA's cells as they are: the paper's method) */
    double seam_shift;   /* mm: the seams move about this far: the robots'
                            target areas alternately up and down by what
                            a seam as long as the cell is wide sweeps
                            (cells.h), so a layer's seams lie apart from
                            those of a layer without.  0 = none (the
                            default) */
    double seam_stagger; /* mm, MP_SEAM_STAGGER: a part's odd layers are
                            partitioned with seam_shift this (the
                            planner's: plan.h), so seams do not stack
                            through the height.  0 = stacked seams */
    mp_robot robot;      /* the robot model */
    const mp_pt *bases;  /* nbases robot bases (borrowed for the call; the
                            result keeps a copy): robot k stands at
                            bases[k], its site is the boundary point
                            nearest to it, it prints only within reach of
                            it; bases whose robot reaches no region of the
                            layer idle.  NULL = no bases */
    size_t nbases;       /* [0, MP_MAX_ROBOTS] */
} mp_params;

enum { MP_BALANCE_GA = 0, MP_BALANCE_EXACT = 1, MP_BALANCE_TIME = 2 };

/* The parameters' one table: every number and word of mp_params (all but
 * the bases), from which the defaults and the checks (here), the JSON
 * reader and writer (proto), the command line's options and help and the
 * documentation's list (the CLI) are made.
 *   X(name, arg, type, field, lo, hi, bounds, default, unit, help)
 * name: the JSON member, params.NAME ("robot.KEY": KEY of the robot
 * object), and with '-' for '_' the option --NAME (a flag whose default is
 * on: --no-NAME; robot.KEY: KEY=V in --robot); arg: the option's value in
 * the help; lo, hi: the range, MP_PARAM_OPEN_LO / _OPEN_HI excluding an
 * end and MP_PARAM_NONE0 allowing 0 too, meaning none (null in JSON);
 * unit: the unit, or for MP_PARAM_WORD the words, '|' between them, the
 * field holding the word's index.  The order is the JSON writer's. */
#define MP_PARAMS(X)                                                                                           \
    X("alpha", "A", MP_PARAM_REAL, alpha, 0, 1, 0, 0.2, "",                                                    \
      "the selection stops when a disk adds less than A times the first's area (higher: fewer robots)")        \
    X("max_robots", "M", MP_PARAM_INT, max_robots, 1, MP_MAX_ROBOTS, MP_PARAM_NONE0, 0, "",                    \
      "never suggest more than M robots (0: no cap)")                                                          \
    X("robots", "N", MP_PARAM_INT, robots, 1, MP_MAX_ROBOTS, MP_PARAM_NONE0, 0, "",                            \
      "use N robots, skip the selection (robot-centric mode; 0: the selection's N)")                           \
    X("samples", "K", MP_PARAM_INT, samples, 16, MP_MAX_SAMPLES, 0, 1000, "",                                  \
      "boundary samples in total (unless spacing)")                                                            \
    X("spacing", "H", MP_PARAM_REAL, spacing, 0, MP_MAX_COORD, MP_PARAM_OPEN_LO | MP_PARAM_NONE0, 0, "mm",     \
      "boundary sample spacing, instead of samples (0: use samples)")                                          \
    X("population", "P", MP_PARAM_INT, population, 2, MP_MAX_POPULATION, 0, 60, "", "GA population")           \
    X("generations", "G", MP_PARAM_INT, generations, 0, MP_MAX_GENERATIONS, 0, 50, "",                         \
      "GA generations at most")                                                                                \
    X("stall", "S", MP_PARAM_INT, stall, 1, MP_MAX_GENERATIONS, 0, 50, "",                                     \
      "stop the GA after S generations without gain")                                                          \
    X("refine", "", MP_PARAM_FLAG, refine, 0, 1, 0, 1, "",                                                     \
      "the local search along the boundary after the GA")                                                      \
    X("prune_angle", "D", MP_PARAM_REAL, prune_angle, 0, 180, MP_PARAM_OPEN_HI, 10, "degrees",                 \
      "drop MAT ridges whose samples subtend less than D (0 keeps all)")                                       \
    X("seed", "S", MP_PARAM_SEED, seed, 0, 9007199254740991.0, 0, 1, "",                                       \
      "random seed: same input + parameters + seed = same output; drives the placement only, never N")         \
    X("mat", "", MP_PARAM_FLAG, want_mat, 0, 1, 0, 0, "", "the MAT graph in the result")                       \
    X("select_on", "WHAT", MP_PARAM_WORD, select_hull, 0, 1, 0, 0, "layer|hull",                               \
      "count robots on the layer or on its convex hull (slender layers)")                                      \
    X("min_part_area", "F", MP_PARAM_REAL, min_region_area, 0, 1, 0, 0.01, "",                                 \
      "regions under this share of the layer's area are islands of another region's robot")                    \
    X("balance", "MODE", MP_PARAM_WORD, balance, 0, 2, 0, MP_BALANCE_EXACT, "ga|exact|time",                   \
      "ga: the GA's cells as they are; exact: weights make the cells' areas equal; time: then their "          \
      "print times, walls and islands included")                                                               \
    X("seam_shift", "S", MP_PARAM_REAL, seam_shift, 0, MP_MAX_COORD, 0, 0, "mm",                               \
      "the seams move about S: the robots' areas alternately up and down by what S sweeps (0: balanced)")     \
    X("seam_stagger", "S", MP_PARAM_REAL, seam_stagger, 0, MP_MAX_COORD, 0, MP_SEAM_STAGGER, "mm",             \
      "a part's odd layers get seam_shift S, so seams do not stack through the height (0: stacked)")          \
    X("robot.reach", "R", MP_PARAM_REAL, robot.reach, 0, MP_MAX_COORD, MP_PARAM_OPEN_LO | MP_PARAM_NONE0,      \
      MP_ROBOT_REACH, "mm", "how far a robot prints from its base (0: unlimited)")                             \
    X("robot.line", "W", MP_PARAM_REAL, robot.line, 0.01, 100, 0, MP_ROBOT_LINE, "mm",                         \
      "the printed line's width")                                                                              \
    X("robot.height", "H", MP_PARAM_REAL, robot.height, 0, 100, MP_PARAM_OPEN_LO, MP_ROBOT_HEIGHT, "mm",       \
      "the bead's height, a print's layer height: beads W - H (1 - pi/4) apart")                               \
    X("robot.speed", "V", MP_PARAM_REAL, robot.speed, 0, 1e4, MP_PARAM_OPEN_LO, MP_ROBOT_SPEED, "mm/s",        \
      "print speed")                                                                                           \
    X("robot.travel", "T", MP_PARAM_REAL, robot.travel, 0, 1e5, MP_PARAM_OPEN_LO, MP_ROBOT_TRAVEL, "mm/s",     \
      "travel speed")                                                                                          \
    X("robot.seam_overlap", "O", MP_PARAM_REAL, robot.seam_overlap, 0, 100, 0, MP_ROBOT_SEAM_OVERLAP, "mm",      \
      "how far two robots' beads overlap at a seam (0: butt joints)")                                          \
    X("robot.accel", "A", MP_PARAM_REAL, robot.accel, 0, 1e6, 0, MP_ROBOT_ACCEL, "mm/s²",                      \
      "acceleration: each move a trapezoid from and to 10 mm/s (0: none)")                                     \
    X("robot.walls", "K", MP_PARAM_INT, robot.walls, 0, 100, 0, MP_ROBOT_WALLS, "", "perimeters per cell")     \
    X("robot.infill", "D", MP_PARAM_REAL, robot.infill, 0, 1, MP_PARAM_OPEN_LO, MP_ROBOT_INFILL, "",           \
      "infill density (1: solid)")                                                                             \
    X("robot.wait", "S", MP_PARAM_REAL, robot.wait, 0, 86400, 0, MP_ROBOT_WAIT, "s",                           \
      "the pause between two layers")                                                                          \
    X("robot.min_cell", "A", MP_PARAM_REAL, robot.min_cell, 0, 1e12, 0, MP_ROBOT_MIN_CELL, "mm²",              \
      "the smallest cell worth a robot: N is at most the layer's area over it (0: no cap)")                    \
    X("robot.base_spacing", "B", MP_PARAM_REAL, robot.base_spacing, 0, MP_MAX_COORD, 0, MP_ROBOT_BASE_SPACING,  \
      "mm", "the least distance between two robots' bases (0: none)")                                          \
    X("robot.clearance", "C", MP_PARAM_REAL, robot.clearance, 0, MP_MAX_COORD, 0, MP_ROBOT_CLEARANCE, "mm",     \
      "the least distance between two robots' nozzles printing at the same moment (0: none)")                  \
    X("robot.standoff", "O", MP_PARAM_REAL, robot.standoff, 0, MP_MAX_COORD, 0, MP_ROBOT_STANDOFF, "mm",        \
      "how far outside the part's footprint a planned base stands")                                            \
    X("robot.mobile", "M", MP_PARAM_INT, robot.mobile, 0, 1, 0, 0, "",                                         \
      "1: mobile robots, free positions on every layer; 0: fixed bases, planned once per part")

typedef enum mp_param_type {
    MP_PARAM_REAL,  /* a number */
    MP_PARAM_INT,   /* an integer (an int field) */
    MP_PARAM_FLAG,  /* true or false (an int field, 0 or 1) */
    MP_PARAM_SEED,  /* an integer up to 2^53 - 1 (a uint64_t field) */
    MP_PARAM_WORD   /* one of the unit's words (an int field: its index) */
} mp_param_type;
enum { MP_PARAM_OPEN_LO = 1, MP_PARAM_OPEN_HI = 2, MP_PARAM_NONE0 = 4 };

/* One row of MP_PARAMS. */
typedef struct mp_param_info {
    const char *name, *arg;
    mp_param_type type;
    double lo, hi;
    int bounds;
    double def;
    const char *unit, *help;
} mp_param_info;

/* The rows: k in [0, mp_param_count()); NULL past the end. */
size_t mp_param_count(void);
const mp_param_info *mp_param_at(size_t k);
/* The row named name ("alpha", "robot.reach"), or -1; and the row named
 * name among table[0..n) (any table of this form), or NULL. */
int mp_param_index(const char *name);
const mp_param_info *mp_param_find(const mp_param_info *table, size_t n, const char *name);
/* For "did you mean": the row of table[0..n) whose name, with prefix
 * ("robot." or "") taken off, is nearest to name by edit distance, at
 * most 2 edits away (the shorter name on ties), or NULL. */
const mp_param_info *mp_param_near(const mp_param_info *table, size_t n, const char *prefix, const char *name);
/* The edit distance of two names (Levenshtein; 99 for one over 63 bytes). */
size_t mp_param_distance(const char *a, const char *b);
/* Field k of p as a double, and set from one (the caller checks it). */
double mp_param_get(const mp_params *p, size_t k);
void mp_param_set(mp_params *p, size_t k, double v);
/* The functions below take a row: of MP_PARAMS, or of another table of
 * the same form (the protocol's part members, proto/members.h). */
/* MP_OK when v is a value of row r, else MP_EPARAM: "NAME must be
 * DESCRIPTION, got V". */
int mp_param_check(const mp_param_info *r, double v, mp_error *err);
/* What row r takes, in words: "a number in (0, 100] mm", "an integer in
 * [1, 256], or 0", "'layer' or 'hull'", "true or false". */
void mp_param_describe(const mp_param_info *r, char *buf, size_t n);
/* v as the table writes numbers: integers under 10^6 whole, others in
 * the fewest digits that read back as v ("1e+07", "0.01"). */
void mp_param_number(double v, char *buf, size_t n);
/* The index of word among row r's words, or -1; and the word of index i
 * into buf (empty when there is none). */
int mp_param_word(const mp_param_info *r, const char *word);
void mp_param_word_at(const mp_param_info *r, int i, char *buf, size_t n);

void mp_params_init(mp_params *p);

/* Checks every field against its documented range: MP_OK, or MP_EPARAM
 * with err naming the field.  mp_partition() does the same first. */
int mp_params_check(const mp_params *p, mp_error *err);

/* Pipeline stages, reported to the progress callback. */
typedef enum mp_stage {
    MP_STAGE_VALIDATE,
    MP_STAGE_MAT,
    MP_STAGE_SELECT, /* selection done: robots and selection are final */
    MP_STAGE_PLACE,  /* once per GA generation */
    MP_STAGE_CELLS
} mp_stage;

struct mp_result;

typedef struct mp_progress {
    mp_stage stage;
    int generation;      /* MP_STAGE_PLACE: generations done */
    int generations;     /* MP_STAGE_PLACE: maximum */
    double best;         /* MP_STAGE_PLACE: best objective so far, mm^4 */
    const struct mp_result *partial; /* robots, selection, mat sizes so far */
} mp_progress;

/* Per-call context.  Every field is optional (zero = unused).  The core
 * checks *cancel and the deadline inside its long loops and then fails with
 * MP_ECANCELED or MP_EDEADLINE; the progress callback runs on the calling
 * thread and must not call back into the core with the same context. */
typedef struct mp_ctx {
    void (*progress)(void *user, const mp_progress *p);
    void *user;
    const mp_atomic_int *cancel; /* nonzero = stop */
    int64_t deadline_ns;      /* CLOCK_MONOTONIC, 0 = none */
    double max_work;          /* the cost model's limit: a layer whose
                                 placement would take more face evaluations
                                 (faces x fitness evaluations, summed over
                                 the regions) is refused with MP_ETOOLARGE
                                 before it starts; 0 = MP_DEFAULT_MAX_WORK */
    const struct mp_result *warm; /* a warm start, e.g. the layer below's
                                 result (borrowed): the placement of each
                                 region starts from its sites moved to the
                                 nearest boundary sample of this layer
                                 (see mp_result_follow for the robot ids) */
} mp_ctx;

/* The clock of mp_ctx.deadline_ns (CLOCK_MONOTONIC, ns): the one clock
 * helper of the core, the daemon and the command line. */
int64_t mp_now_ns(void);

/* About 2 to 5 s of placement on one core of the development machine. */
#define MP_DEFAULT_MAX_WORK 6e7

/* One selected medial-axis vertex, in selection order. */
typedef struct mp_pick {
    double x, y, r;  /* centre and radius of the inscribed disk, mm */
    int degree;      /* pieces of boundary its disk touches = robots it
                        asks for (paper section 3.2) */
    double f;        /* gain: new area covered, mm^2 */
    double ratio;    /* f / f(v_1) */
    size_t vertex;   /* index in the MAT graph */
} mp_pick;

typedef struct mp_site {
    double x, y;     /* mm, on the boundary */
    size_t ring;     /* ring index (file order) */
    double s;        /* arc length from the ring's vertex 0 in the input, along
                        the ring oriented outer counter-clockwise, holes
                        clockwise, mm */
    size_t sample;   /* boundary sample index */
} mp_site;

/* A polygon of a cell: rings[0] outer (counter-clockwise), then holes. */
typedef struct mp_cell_ring {
    mp_pt *pts;
    size_t n;
} mp_cell_ring;

typedef struct mp_cell_poly {
    mp_cell_ring *rings;
    size_t nrings;
} mp_cell_poly;

/* A small region (under min_region_area) that a robot prints besides its
 * cell. */
typedef struct mp_island {
    size_t region;    /* polygon index (file order) */
    double area;      /* mm^2 */
    mp_cell_poly poly;
} mp_island;

typedef struct mp_cell {
    size_t robot;
    size_t region;    /* polygon index (file order) of the cell */
    double area;      /* mm^2: the cell and its islands (the robot's work) */
    double share;     /* area / layer area */
    int connected;    /* 1 if the cell is one polygon (always, but for a
                         failure of the construction) */
    int site_inside;  /* 1 if its site lies on the cell; 0 when the cell
                         kept a larger piece of its power cell than the
                         one at its site, or a weight moved the border
                         past it (checked before the result leaves) */
    double weight;    /* mm^2, the exact balance's weight (0 otherwise) */
    mp_pt from;       /* where the robot stands: its base, or its site */
    double reach_mm;  /* the farthest point of the cell and its islands
                         from `from` */
    double toolpath_mm; /* printed length: walls and infill (robot.h) */
    double travel_mm; /* moves between printed pieces */
    double time_s;    /* toolpath / speed + travel / travel speed */
    mp_cell_poly *polys;
    size_t npolys;
    mp_island *islands;
    size_t nislands;
} mp_cell;

/* One task of a layer's schedule: a robot's safe zone (farther than the
 * clearance from every other robot's cell) or one of its border zones
 * (within the clearance of a neighbour's cell). */
typedef struct mp_task {
    size_t robot;        /* the cell's robot id */
    int border;          /* 0: its safe zone; 1: a border zone */
    size_t near;         /* border: the neighbour's robot id */
    mp_cell_poly *polys; /* the zone (owned) */
    size_t npolys;
    double area;         /* mm^2 */
    double time_s;       /* its share of the cell's print time (by area) */
    double start_s, end_s;
} mp_task;

/* When each robot prints each of its zones: a robot does one task at a
 * time, and two tasks of different robots at the same moment are at
 * least robot.clearance apart (schedule.h). */
typedef struct mp_schedule {
    double makespan_s;   /* the layer's print time, waits included */
    double lower_bound_s; /* no schedule is shorter: the busiest robot's
                            own work, or a set of tasks that pairwise
                            cannot run at once (schedule.h) */
    const char *method;  /* "none" (no clearance: every cell at once),
                            "list" (list scheduling over the conflicts),
                            "milp" (then solved exactly, GLPK) */
    int optimal;         /* the makespan is the lower bound */
    size_t conflicts;    /* pairs of tasks of different robots closer
                            than the clearance (they never overlap in time) */
    size_t arm_crossings; /* pairs whose straight arms (base to the zone's
                            centre) would cross: kept apart in time too */
    mp_task *tasks;      /* ntasks, by robot then start */
    size_t ntasks;
} mp_schedule;

/* One step of the robot count as a function of alpha: any alpha with
 * from < alpha <= to selects `selected` vertices and gives `robots`. */
typedef struct mp_alpha_step {
    double from, to;
    int robots;
    size_t selected;
} mp_alpha_step;

/* Layers whose area exceeds this many times that of their largest
 * inscribed disk are flagged slender (paper section 6.2: the medial axis
 * gives no geometric hint there, N grows with the length). */
#define MP_SLENDER_THINNESS 20.0

typedef struct mp_mat_vertex {
    double x, y, r;  /* centre and radius of the inscribed disk, mm */
    int degree;      /* pieces of boundary the disk touches (paper 3.2) */
} mp_mat_vertex;

typedef struct mp_mat_graph {
    mp_mat_vertex *v;
    size_t nv;
    size_t (*e)[2];
    size_t ne;
} mp_mat_graph;

typedef struct mp_result {
    mp_params params;        /* effective parameters */
    double area;             /* layer area, mm^2 */
    size_t rings, vertices;  /* after normalisation */
    double z;
    int has_z;
    size_t samples;
    size_t mat_vertices, mat_edges, branch_points; /* branch points: vertices
                                with three or more graph edges */
    mp_mat_graph *graph;     /* NULL unless params.want_mat */
    mp_pick *selection;
    size_t nselection;
    int robots;              /* N */
    int capped;              /* 1 if max_robots, or the robots' min_cell,
                                limited N */
    const char *stop_reason; /* why selection stopped: "alpha", "max_robots",
                                "min_cell" (the layer is too small for more),
                                "exhausted" or "robots_given" (static) */
    double stop_f, stop_ratio; /* gain and ratio of the candidate that
                                  stopped it (0 when none) */
    mp_alpha_step *alpha_curve;  /* N(alpha) over (0, 1], ascending alpha */
    size_t nalpha;
    double stop_margin;      /* how far alpha may move before N changes
                                (HUGE_VAL when it never does) */
    double thinness;         /* layer area / (pi r_max^2), r_max the radius
                                of the largest inscribed disk */
    int slender;             /* thinness > MP_SLENDER_THINNESS */
    int robots_from_selection; /* N the selection (or params.robots) asked
                                  for, after the min_cell cap: robots is
                                  this plus robots_for_reach (with bases:
                                  the bases that reach the layer) */
    size_t nregions;         /* polygons of the layer */
    int *robots_by_region;   /* robots of each polygon (0: islands) */
    int balance_iterations;  /* MP_BALANCE_EXACT: weight updates made */
    size_t pieces_moved;     /* pieces of power cells cut off by a concavity
                                or hole and given to a neighbour (the only
                                places where a seam bends) */
    mp_site *sites;          /* robots entries */
    mp_cell *cells;          /* robots entries */
    struct {
        double max_over_min, range_over_mean, cv, objective; /* over all cells */
        double within_regions; /* the largest max/min among the cells of one region */
        double efficiency;   /* (layer area / N) / the largest robot's work
                                (cell and islands): 1 is perfect */
    } imbalance;
    struct {
        int generations;     /* generations run */
        long evaluations;    /* fitness evaluations (GA + refinement) */
        double ga_objective; /* best objective when the GA stopped */
        double objective;    /* of the sites it returned (the cells' before
                                any weights), mm^4, summed over regions */
        const char *placement; /* "ga", or "even" (static): the faces the
                                GA measures could not be built on this
                                layer, so the sites were spread evenly
                                along each outer ring before the exact
                                balance */
    } search;
    struct {
        double validate, mat, select, place, cells, schedule, total;
    } timing_ms;
    double time_s;           /* the layer's print time: its slowest robot */
    int robots_for_reach;    /* robots added to the selection's N so that
                                every cell is within reach (0 mostly) */
    mp_pt *bases;            /* params.nbases entries (owned copy), or NULL */
    double carried_max;      /* after mp_result_follow: the share of the
                                layer's area over the layer below's: the
                                most `carried` can be; -1 otherwise */
    double carried;          /* after mp_result_follow: the share of the
                                layer's area printed by the robot with the
                                same id in the layer below; -1 otherwise */
    mp_schedule schedule;    /* the cells' zones in time (time_s is its
                                makespan) */
} mp_result;

/* Runs the whole pipeline on one layer.  Returns MP_OK and sets *out (the
 * caller owns it; free with mp_result_free), or an error code with err
 * filled and *out NULL.  ctx may be NULL. */
int mp_partition(const mp_layer_in *layer, const mp_params *params,
                 const mp_ctx *ctx, mp_result **out, mp_error *err);

/* Steps 1 and 2 alone: the robot count the selection gives the layer
 * (after the robots' min_cell cap; params.robots when given), without
 * placing them: about the MAT's cost, a fraction of a partition's.  A
 * planner sizes a part's team from it before partitioning (plan.h).
 * Returns MP_OK with *robots, or an error code with err filled. */
int mp_count(const mp_layer_in *layer, const mp_params *params, const mp_ctx *ctx, int *robots, mp_error *err);

/* Robots that keep their place: renumbers cur's robots (sites and cells)
 * so that robot k prints as much as possible of what robot k of prev (the
 * layer below) printed, the largest overlaps matched first; robots left
 * over take the free ids.  Sets cur->carried.  MP_OK, or MP_ENOMEM (cur
 * unchanged). */
int mp_result_follow(const mp_result *prev, mp_result *cur, mp_error *err);

/* The same for a team of `team` robots (ids 0 .. team - 1, team >=
 * cur->robots; 0 = cur->robots): prev's ids may be any of the team's, a
 * robot not matched takes the lowest free id; cur's sites and cells are
 * left in ascending id order, cells[k].robot their ids. */
int mp_result_follow_team(const mp_result *prev, mp_result *cur, int team, mp_error *err);

/* Releases a result; NULL is a no-op. */
void mp_result_free(mp_result *r);

/* Programs for the robots (Marlin/RepRap G-code: G90 absolute XYZ, M83
 * relative E, feeds in mm/min).  A layer's program per robot starts with
 * a move to its park and a `; SYNC layer L` line, the barrier at which
 * the cell holds every robot until all have arrived; then its tasks in
 * the schedule's order, each after a `; TASK` comment, waits as G4 dwells
 * at the park (gcode.c says how the programs keep the clearance). */
typedef struct mp_gcode_opts {
    int layer;            /* its index in the part (0: a lone layer); the
                             infill runs along x on even layers, y on odd */
    double z;             /* mm: the nozzle's height on this layer (the
                             bead's height is robot.height) */
    double filament;      /* mm: filament diameter (MP_GCODE_FILAMENT) */
    double retract;       /* mm of filament pulled back for travel */
    double retract_speed; /* mm/s */
    double hop;           /* mm: z lift for travel */
    int robot_frame;      /* 1: X and Y from each robot's base (where it
                             stands); 0: the cell's frame */
} mp_gcode_opts;

#define MP_GCODE_FILAMENT 1.75
#define MP_GCODE_RETRACT 0.8       /* PrusaSlicer's Original Prusa i3 MK3 profile */
#define MP_GCODE_RETRACT_SPEED 35.0
#define MP_GCODE_HOP 0.4

/* Opts with the defaults above, for layer `layer` at z. */
mp_gcode_opts mp_gcode_defaults(int layer, double z);

/* Writes r's layer programs: out[k] (r->robots entries) is cells[k]'s
 * robot's, malloc'd and NUL-terminated, the caller frees each; *makespan_s
 * (may be NULL) the programs' time from the SYNC to the last robot's end
 * of printing.  MP_OK, MP_ENOMEM or MP_EGEOM (out[] all NULL then). */
int mp_gcode_layer(const mp_result *r, const mp_gcode_opts *o, char **out, double *makespan_s, mp_error *err);

/* A robot with no cell on the layer: its move to *park (NULL: it stays
 * where it is), the layer's SYNC and an `; idle` line, malloc'd into *out.
 * MP_OK or MP_ENOMEM. */
int mp_gcode_idle(const mp_params *p, const mp_pt *park, const mp_gcode_opts *o, char **out, mp_error *err);

/* The layer's program for every robot of a team of `team` (ids 0 .. team
 * - 1, every cell's robot among them): out[id] (team entries) is robot
 * id's, mp_gcode_layer's for a robot with a cell, mp_gcode_idle's at
 * bases[id] (NULL: in place) for one without; the caller frees each.
 * MP_OK, MP_ENOMEM, MP_EGEOM, or MP_EPARAM for a cell beyond the team
 * (out[] all NULL then). */
int mp_gcode_team(const mp_result *r, const mp_gcode_opts *o, size_t team, const mp_pt *bases, char **out, mp_error *err);

/* The head of robot `robot`'s program (standing at *base; NULL: a mobile
 * robot): `; key = value` comments as PrusaSlicer writes them, then G21,
 * G90, M83.  Malloc'd into *out; MP_OK or MP_ENOMEM. */
int mp_gcode_header(const mp_params *p, size_t robot, const mp_pt *base, const mp_gcode_opts *o, char **out,
                    mp_error *err);

/* A robot's cells as a solid: a triangle mesh (xyz 3 doubles a vertex,
 * tri 3 indices a triangle, counter-clockwise seen from outside) of closed
 * prisms. */
typedef struct mp_solid {
    size_t robot;
    double *xyz;
    size_t nv;
    size_t *tri;
    size_t nt;
} mp_solid;

/* The solids of the robots K < team that have a cell: their cells and
 * islands of layer k (layers[k]; NULL: none) extruded from z0[k] to
 * z1[k], each polygon a closed prism (its faces by a constrained Delaunay
 * triangulation).  *out has *count solids in robot order, freed with
 * mp_solids_free.  MP_OK, MP_ENOMEM or MP_EGEOM. */
int mp_solids(const mp_result *const *layers, const double *z0, const double *z1, size_t n, size_t team, mp_solid **out,
              size_t *count, mp_error *err);
void mp_solids_free(mp_solid *s, size_t count);

#ifdef __cplusplus
}
#endif

#endif
