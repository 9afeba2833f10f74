/*
 * geom_voronoi.cpp - Voronoi diagram of the boundary samples, with CGAL.
 *
 * Implements mp_geom_voronoi() from geom.h: a Delaunay_triangulation_2 with
 * exact predicates, whose finite faces give the Voronoi vertices
 * (circumcentres) and whose edges between two finite faces give the finite
 * Voronoi ridges.  The output order is canonical (faces sorted by their
 * sorted triple of sample indices), so it does not depend on CGAL's
 * internal memory layout.  No exception leaves this file.
 */
#include "geom.h"
#include "geom_guard.hpp"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <new>
#include <stdexcept>
#include <vector>

namespace {

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Triangulation_vertex_base_with_info_2<size_t, K> Vb;
typedef CGAL::Triangulation_face_base_with_info_2<size_t, K> Fb;
typedef CGAL::Triangulation_data_structure_2<Vb, Fb> Tds;
typedef CGAL::Delaunay_triangulation_2<K, Tds> DT;

/* Inserts the points with their indices as info, in CGAL's spatial order
 * (deterministic: its shuffle uses a locally seeded generator). */
void insert_points(DT &dt, const double *xy, size_t n)
{
    std::vector<std::pair<K::Point_2, size_t>> pts;
    pts.reserve(n);
    for (size_t i = 0; i < n; i++) pts.emplace_back(K::Point_2(xy[2 * i], xy[2 * i + 1]), i);
    dt.insert(pts.begin(), pts.end());
}

struct FaceRec {
    std::array<size_t, 3> key; /* sorted sample indices */
    DT::Face_handle f;
};

int voronoi_body(const double *xy, size_t n, double **vxy, size_t **vsm, size_t *nv,
                 mp_geom_ridge **ridges, size_t *nr)
{
    DT dt;
    insert_points(dt, xy, n);
    std::vector<FaceRec> faces;
    faces.reserve(2 * n);
    for (DT::Finite_faces_iterator f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
        FaceRec r;
        for (int k = 0; k < 3; k++) r.key[k] = f->vertex(k)->info();
        std::sort(r.key.begin(), r.key.end());
        r.f = f;
        faces.push_back(r);
    }
    std::sort(faces.begin(), faces.end(), [](const FaceRec &a, const FaceRec &b) { return a.key < b.key; });
    size_t m = faces.size();
    for (DT::All_faces_iterator f = dt.all_faces_begin(); f != dt.all_faces_end(); ++f) f->info() = (size_t)-1;
    for (size_t i = 0; i < m; i++) faces[i].f->info() = i; /* canonical index */
    double *v = (double *)std::malloc(sizeof(double) * 2 * (m ? m : 1));
    size_t *vs = (size_t *)std::malloc(sizeof(size_t) * 3 * (m ? m : 1));
    mp_geom_ridge *rr = (mp_geom_ridge *)std::malloc(sizeof(mp_geom_ridge) * (3 * m / 2 + n + 3));
    if (!v || !vs || !rr) {
        std::free(v);
        std::free(vs);
        std::free(rr);
        throw std::bad_alloc();
    }
    size_t ne = 0;
    for (size_t i = 0; i < m; i++) {
        DT::Face_handle f = faces[i].f;
        K::Point_2 c = dt.circumcenter(f);
        v[2 * i] = c.x();
        v[2 * i + 1] = c.y();
        for (int k = 0; k < 3; k++) vs[3 * i + k] = faces[i].key[k];
        for (int k = 0; k < 3; k++) { /* ridges to later faces (each once) and rays to the infinite ones */
            size_t j = f->neighbor(k)->info();
            if (j != (size_t)-1 && j <= i) continue;
            mp_geom_ridge r;
            r.v[0] = i;
            r.v[1] = j;
            r.s[0] = f->vertex(f->ccw(k))->info(); /* the edge with the (counter-clockwise) face on its left */
            r.s[1] = f->vertex(f->cw(k))->info();
            if (j != (size_t)-1 && r.s[0] > r.s[1]) std::swap(r.s[0], r.s[1]);
            rr[ne++] = r;
        }
    }
    std::sort(rr, rr + ne, [](const mp_geom_ridge &a, const mp_geom_ridge &b) {
        return a.v[0] != b.v[0] ? a.v[0] < b.v[0] : a.v[1] < b.v[1];
    });
    *vxy = v;
    *vsm = vs;
    *nv = m;
    *ridges = rr;
    *nr = ne;
    return MP_GEOM_OK;
}

} // namespace

extern "C" int mp_geom_voronoi(const double *xy, size_t n, double **vxy, size_t **vsamples, size_t *nv,
                               mp_geom_ridge **ridges, size_t *nr, char *msg,
                               size_t msglen) noexcept
{
    *vxy = nullptr;
    *vsamples = nullptr;
    *ridges = nullptr;
    *nv = *nr = 0;
    return mp_geom::guarded([&] { return voronoi_body(xy, n, vxy, vsamples, nv, ridges, nr); }, msg, msglen,
                            "the Voronoi diagram");
}

extern "C" int mp_geom_orientation(const double *a, const double *b, const double *c) noexcept
{
    CGAL::Orientation o = CGAL::orientation(K::Point_2(a[0], a[1]), K::Point_2(b[0], b[1]), K::Point_2(c[0], c[1]));
    return o == CGAL::LEFT_TURN ? 1 : o == CGAL::RIGHT_TURN ? -1 : 0;
}
