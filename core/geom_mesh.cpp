/*
 * geom_mesh.cpp - meshes through CGAL (geom.h): STL, OBJ and OFF read
 * into a triangle soup with CGAL's stream readers, the soup turned into a
 * Surface_mesh and cut by planes with Polygon_mesh_slicer (an AABB tree
 * built once per mesh).
 */
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/OBJ.h>
#include <CGAL/IO/OFF.h>
#include <CGAL/IO/STL.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_slicer.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>

#include <array>
#include <cstdlib>
#include <cstring>
#include <list>
#include <sstream>
#include <string>
#include <vector>

#include "geom.h"
#include "geom_guard.hpp"

namespace {

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef K::Point_3 Point;
typedef CGAL::Surface_mesh<Point> Mesh;
typedef std::vector<Point> Polyline;

struct slicer {
    Mesh mesh;
    CGAL::Polygon_mesh_slicer<Mesh, K> *cut = nullptr;
    ~slicer() { delete cut; }
};

template <class T> T *c_array(size_t n)
{
    T *p = static_cast<T *>(std::malloc(sizeof(T) * (n ? n : 1)));
    if (!p) throw std::bad_alloc();
    return p;
}

} // namespace

extern "C" int mp_geom_mesh_read(const char *data, size_t len, const char *format, double **xyz, size_t *nv,
                                 size_t **tri, size_t *nt, char *msg, size_t msglen) noexcept
{
    *xyz = nullptr, *tri = nullptr, *nv = *nt = 0;
    return mp_geom::guarded(
        [&]() {
            std::vector<Point> pts;
            std::vector<std::vector<std::size_t>> faces;
            std::istringstream is(std::string(data, len), std::ios::in | std::ios::binary);
            bool ok = !std::strcmp(format, "stl")   ? CGAL::IO::read_STL(is, pts, faces)
                      : !std::strcmp(format, "obj") ? CGAL::IO::read_OBJ(is, pts, faces)
                                                    : CGAL::IO::read_OFF(is, pts, faces);
            if (!ok) {
                mp_geom::set_msg(msg, msglen, "the file could not be read as that format");
                return MP_GEOM_EFAIL;
            }
            size_t ntri = 0;
            for (const auto &f : faces) {
                if (f.size() < 3) continue;
                for (std::size_t v : f)
                    if (v >= pts.size()) {
                        mp_geom::set_msg(msg, msglen, "a face names a vertex that does not exist");
                        return MP_GEOM_EFAIL;
                    }
                ntri += f.size() - 2;
            }
            double *p = c_array<double>(3 * pts.size());
            size_t *t = nullptr;
            try {
                t = c_array<size_t>(3 * ntri);
            } catch (...) {
                std::free(p);
                throw;
            }
            for (size_t i = 0; i < pts.size(); i++)
                p[3 * i] = pts[i].x(), p[3 * i + 1] = pts[i].y(), p[3 * i + 2] = pts[i].z();
            size_t k = 0;
            for (const auto &f : faces)
                for (size_t j = 2; j < f.size(); j++) t[k++] = f[0], t[k++] = f[j - 1], t[k++] = f[j];
            *xyz = p, *nv = pts.size(), *tri = t, *nt = ntri;
            return MP_GEOM_OK;
        },
        msg, msglen, "reading the mesh");
}

extern "C" int mp_geom_slicer_new(const double *xyz, size_t nv, const size_t *tri, size_t nt, int *closed, void **h,
                                  char *msg, size_t msglen) noexcept
{
    *h = nullptr;
    *closed = 0;
    return mp_geom::guarded(
        [&]() {
            std::vector<Point> pts(nv);
            for (size_t i = 0; i < nv; i++) pts[i] = Point(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
            std::vector<std::array<std::size_t, 3>> faces;
            faces.reserve(nt);
            for (size_t i = 0; i < nt; i++) { /* a triangle that repeats a vertex has no area (and loops
                                                 orient_polygon_soup forever: found by fuzz_mesh) */
                size_t a = tri[3 * i], b = tri[3 * i + 1], c = tri[3 * i + 2];
                if (a != b && b != c && a != c) faces.push_back({a, b, c});
            }
            namespace PMP = CGAL::Polygon_mesh_processing;
            PMP::orient_polygon_soup(pts, faces); /* may duplicate vertices on non-manifold edges */
            slicer *s = new slicer();
            try {
                PMP::polygon_soup_to_polygon_mesh(pts, faces, s->mesh);
                *closed = CGAL::is_closed(s->mesh) ? 1 : 0;
                s->cut = new CGAL::Polygon_mesh_slicer<Mesh, K>(s->mesh);
            } catch (...) {
                delete s;
                throw;
            }
            *h = s;
            return MP_GEOM_OK;
        },
        msg, msglen, "building the mesh");
}

extern "C" void mp_geom_slicer_free(void *h) noexcept
{
    delete static_cast<slicer *>(h);
}

extern "C" int mp_geom_slice(void *h, int axis, double z, double **xy, size_t *npts, size_t **off, int **open,
                             size_t *nlines, char *msg, size_t msglen) noexcept
{
    *xy = nullptr, *off = nullptr, *open = nullptr, *npts = *nlines = 0;
    return mp_geom::guarded(
        [&]() {
            slicer *s = static_cast<slicer *>(h);
            std::list<Polyline> lines;
            K::Plane_3 plane = axis == 0 ? K::Plane_3(1, 0, 0, -z) : axis == 1 ? K::Plane_3(0, 1, 0, -z)
                                                                             : K::Plane_3(0, 0, 1, -z);
            (*s->cut)(plane, std::back_inserter(lines));
            size_t n = 0;
            for (const auto &l : lines) n += l.size();
            double *p = c_array<double>(2 * n);
            size_t *o = nullptr;
            int *op = nullptr;
            try {
                o = c_array<size_t>(lines.size() + 1);
                op = c_array<int>(lines.size());
            } catch (...) {
                std::free(p), std::free(o);
                throw;
            }
            size_t k = 0, li = 0;
            for (const auto &l : lines) {
                o[li] = k;
                op[li] = l.size() < 2 || l.front() != l.back();
                for (const Point &q : l) {
                    double u = axis == 0 ? q.y() : axis == 1 ? q.z() : q.x();
                    double v = axis == 0 ? q.z() : axis == 1 ? q.x() : q.y();
                    p[2 * k] = u, p[2 * k + 1] = v, k++;
                }
                li++;
            }
            o[li] = k;
            *xy = p, *npts = n, *off = o, *open = op, *nlines = lines.size();
            return MP_GEOM_OK;
        },
        msg, msglen, "slicing the mesh");
}
