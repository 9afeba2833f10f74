/*
 * geom_solid.cpp - polygons triangulated for solids (CGAL's constrained
 * Delaunay triangulation).
 *
 * Implements mp_geom_triangulate of geom.h.  A polygon's
 * faces are those inside an odd number of its rings (the faces are
 * flooded from the infinite face, the nesting level rising by one across
 * each constrained edge), so holes and rings that touch are right
 * whatever their orientation.  Crossing constraints (a ring that Clipper
 * rounded into itself by a grid unit) are split where they cross
 * (Exact_predicates_tag).  No exception leaves this file.
 */
#include "geom.h"
#include "geom_guard.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <cstdlib>
#include <cstring>
#include <list>
#include <vector>

namespace {

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
struct FaceInfo {
    int nesting = -1;
};
const size_t UNSET = (size_t)-1;
struct Index {
    size_t v = UNSET; /* the output vertex */
};
typedef CGAL::Triangulation_vertex_base_with_info_2<Index, K> Vb;
typedef CGAL::Triangulation_face_base_with_info_2<FaceInfo, K> Fbi;
typedef CGAL::Constrained_triangulation_face_base_2<K, Fbi> Fb;
typedef CGAL::Triangulation_data_structure_2<Vb, Fb> Tds;
typedef CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag> CDT;

/* Faces reachable from start without crossing a constraint get level;
 * the faces across the constraints met are queued for level + 1. */
void flood(CDT &cdt, CDT::Face_handle start, int level, std::list<CDT::Edge> &border)
{
    if (start->info().nesting != -1) return;
    std::list<CDT::Face_handle> queue{start};
    while (!queue.empty()) {
        CDT::Face_handle f = queue.front();
        queue.pop_front();
        if (f->info().nesting != -1) continue;
        f->info().nesting = level;
        for (int i = 0; i < 3; i++) {
            CDT::Face_handle n = f->neighbor(i);
            if (n->info().nesting != -1) continue;
            if (cdt.is_constrained(CDT::Edge(f, i))) border.push_back(CDT::Edge(f, i));
            else queue.push_back(n);
        }
    }
}

void mark_domains(CDT &cdt)
{
    std::list<CDT::Edge> border;
    flood(cdt, cdt.infinite_face(), 0, border);
    while (!border.empty()) {
        CDT::Edge e = border.front();
        border.pop_front();
        CDT::Face_handle n = e.first->neighbor(e.second);
        if (n->info().nesting == -1) flood(cdt, n, e.first->info().nesting + 1, border);
    }
}

} // namespace

/* A vector's copy, malloc'ed (never NULL: bad_alloc). */
template <class T> T *copy_out(const std::vector<T> &v)
{
    T *p = (T *)std::malloc(sizeof(T) * (v.size() ? v.size() : 1));
    if (!p) throw std::bad_alloc();
    if (!v.empty()) std::memcpy(p, v.data(), sizeof(T) * v.size());
    return p;
}

extern "C" int mp_geom_triangulate(const double *xy, const size_t *ring_len, size_t nrings, double **vxy, size_t *nv,
                                   size_t **tri, size_t *nt, size_t **edge, size_t *ne, char *msg, size_t msglen) noexcept
{
    *vxy = nullptr, *tri = nullptr, *edge = nullptr, *nv = *nt = *ne = 0;
    return mp_geom::guarded([&]() -> int {
        CDT cdt;
        size_t total = 0, next = 0;
        for (size_t r = 0; r < nrings; r++) total += ring_len[r];
        std::vector<CDT::Vertex_handle> h(total);
        for (size_t k = 0; k < total; k++) {
            h[k] = cdt.insert(K::Point_2(xy[2 * k], xy[2 * k + 1]));
            if (h[k]->info().v == UNSET) h[k]->info().v = next++; /* (a point repeated keeps its first index) */
        }
        for (size_t r = 0, at = 0; r < nrings; at += ring_len[r], r++)
            for (size_t k = 0; k < ring_len[r]; k++) {
                CDT::Vertex_handle a = h[at + k], b = h[at + (k + 1) % ring_len[r]];
                if (a != b) cdt.insert_constraint(a, b);
            }
        for (CDT::Finite_vertices_iterator v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v)
            if (v->info().v == UNSET) v->info().v = next++; /* (where constraints cross) */
        mark_domains(cdt);
        std::vector<double> pts(2 * next);
        for (CDT::Finite_vertices_iterator v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v)
            pts[2 * v->info().v] = v->point().x(), pts[2 * v->info().v + 1] = v->point().y();
        std::vector<size_t> t, e;
        for (CDT::Finite_faces_iterator f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
            if (f->info().nesting % 2 != 1) continue;
            for (int c = 0; c < 3; c++) t.push_back(f->vertex(c)->info().v);
            for (int i = 0; i < 3; i++) /* (edge i is opposite vertex i: ccw(i) -> cw(i) keeps the face on its left) */
                if (f->neighbor(i)->info().nesting % 2 != 1)
                    e.push_back(f->vertex(CDT::ccw(i))->info().v), e.push_back(f->vertex(CDT::cw(i))->info().v);
        }
        double *pv = copy_out(pts);
        size_t *pt = nullptr, *pe = nullptr;
        try {
            pt = copy_out(t), pe = copy_out(e);
        } catch (...) {
            std::free(pv), std::free(pt);
            throw;
        }
        *vxy = pv, *nv = next, *tri = pt, *nt = t.size() / 3, *edge = pe, *ne = e.size() / 2;
        return MP_GEOM_OK;
    }, msg, msglen, "triangulating a cell");
}
