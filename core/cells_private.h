/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * cells_private.h - what the three files of a layer's cells share
 * (cells.h): the job of one mp__cells_build, and the stages' functions -
 * regions.c (robots per region, islands), sites.c (placement), cells.c
 * (balance, assembly; the driver).  No other file includes it.
 */
#ifndef MP_CELLS_PRIVATE_H
#define MP_CELLS_PRIVATE_H

#include "cells.h"
#include "faces.h"
#include "place.h"

/* What the stages share. */
typedef struct job {
    const mp__layer *l;
    const mp__bindex *bi;
    const mp_params *p;
    const mp_ctx *ctx;
    mp_result *r;
    double *region_area;  /* per polygon, mm^2 */
    mp_pt *region_mid;    /* area centroid per polygon */
    size_t *first_ring; /* per polygon: its rings are first_ring[p] .. first_ring[p + 1] */
    double plan;        /* the planned makespan: the largest robot's work, mm^2 */
    size_t *group;      /* per polygon: the region whose robots print it */
    size_t *rider;      /* per polygon without robots: the robot printing it */
    double *target;     /* per robot: its cell's area to balance to, mm^2 */
    mp__samples *s;     /* placement samples */
    mp__faces *faces;
    size_t *site;       /* sample index per robot */
    int *owner;         /* per face */
    double *areas;      /* per robot: its cell (islands apart) */
    mp__cells_progress_fn cb;
    mp__cells_time_fn clock; /* MP_BALANCE_TIME's times (NULL: the print times) */
    void *cb_user;
    int gens_done, gens_total;
    size_t *base_of;    /* params.bases: per robot, its base */
    mp_pt *base_at;     /* per base: the boundary point nearest to it */
    size_t *base_region;  /* per base: the region of that point */
    size_t *moved;      /* per region: pieces its power cells gave away */
} job;

/* --- regions.c --- */

/* Areas and centroids of the regions. */
int mp__regions_measure(job *j);

/* Robots per region (cells.h), into r->robots_by_region and j->group; j->plan
 * gets the planned makespan.  The first m regions (largest first) get
 * robots, m chosen for the least makespan (ties: more regions with robots
 * of their own); regions under min_region_area always ride unless no region
 * reaches it.  Layers with very many regions try fewer values of m. */
int mp__regions_share(job *j, int robots);

/* Each island to a robot of its group (the plan's), largest first: the
 * nearest robot whose taking it keeps the group within the makespan so
 * far, else the one that raises it least; then every robot's target, its
 * cell's area (group_makespan). */
int mp__regions_assign_islands(job *j);

/* The islands into the cells of their robots. */
int mp__regions_attach_islands(job *j);

/* seam_shift: the targets of a region's robots k0 .. k0 + m - 1 moved up
 * and down by the area a seam as long as the cell is wide (its area's
 * root) sweeps moving seam_shift mm, at most MP_CELLS_STAGGER_MAX of the
 * target (slender cells' seams are shorter than their width): alternately (+1, -1) for an even m;
 * for an odd m by sin(2 pi k / m), so that no two robots next to each
 * other in a ring of them move alike; the region's total kept. */
void mp__regions_stagger(job *j, size_t k0, size_t m, double area);

/* --- sites.c --- */

/* params.bases: each base's nearest boundary point and its region; the
 * robots are the bases within reach of theirs (every base when reach is
 * 0), listed region by region; a region no base is nearest rides with the
 * robot whose base is nearest to its centroid.  Returns the robots, or
 * minus the code (MP_EUNREACH when no base reaches the layer, MP_ENOMEM)
 * with err. */
int mp__sites_bases_robots(job *j, mp_error *err);

/* params.bases: each robot's site, the sample of its region nearest to its
 * base's boundary point that no robot took before it. */
void mp__sites_at_bases(job *j);

/* Robots that stay put: every region's sites from the warm start (the
 * layer below's sites, cells.h), when each region with two robots or more
 * finds at least one there (warm_fill adds the others); regions with one
 * robot get their middle sample as ever.  1 when every site came so. */
int mp__sites_warm(job *j);

/* Sites for every region: the GA where a region has two robots or more (sites
 * spread evenly when there are no faces). */
int mp__sites_place(job *j, mp_error *err);

/* The placement samples and their faces: faces of about MP_CELLS_GA_SHARE
 * of the smallest cell (h = sqrt of that area; at most about
 * MP_CELLS_GA_FACES of them), boundary samples every h / MP_CELLS_GA_FINE
 * mm. */
int mp__sites_faces(job *j, mp_error *err);

/* The cost model: the placement's work is, per region with a GA, its faces
 * times the evaluations (population x (generations + 1), plus the
 * refinement's budget); past ctx->max_work (MP_DEFAULT_MAX_WORK when 0)
 * the job is refused before it starts, with the figures and what to change. */
int mp__sites_check_work(job *j, mp_error *err);

#endif
