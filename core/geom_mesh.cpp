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

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <list>
#include <istream>
#include <streambuf>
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

/* A read-only stream over the caller's bytes: CGAL's readers without the
 * two copies an istringstream of a std::string makes. */
struct membuf : std::streambuf {
    membuf(const char *p, size_t n)
    {
        char *b = const_cast<char *>(p);
        setg(b, b, b + n);
    }
    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode) override
    {
        char *at = dir == std::ios_base::beg ? eback() + off : dir == std::ios_base::cur ? gptr() + off : egptr() + off;
        if (at < eback() || at > egptr()) return pos_type(off_type(-1));
        setg(eback(), at, egptr());
        return pos_type(at - eback());
    }
    pos_type seekpos(pos_type pos, std::ios_base::openmode mode) override
    {
        return seekoff(off_type(pos), std::ios_base::beg, mode);
    }
};

/* true when the soup is already a closed, consistently oriented mesh
 * whose vertices are manifold - orient_polygon_soup would change nothing:
 * each directed edge once, and around each vertex its triangles form one
 * fan (walked through the third vertex of each edge's triangle).  About a
 * quarter of the memory orient_polygon_soup takes, and less time. */
bool is_oriented_mesh(const std::vector<std::array<std::size_t, 3>> &faces, size_t nv)
{
    if (nv >= (size_t(1) << 32)) return false;
    struct edge {
        std::uint64_t key; /* from << 32 | to */
        std::uint32_t third;
        bool operator<(const edge &o) const { return key < o.key; }
    };
    std::vector<edge> e;
    e.reserve(3 * faces.size());
    for (const auto &f : faces)
        for (int k = 0; k < 3; k++)
            e.push_back({std::uint64_t(f[k]) << 32 | f[(k + 1) % 3], std::uint32_t(f[(k + 2) % 3])});
    std::sort(e.begin(), e.end());
    for (size_t i = 1; i < e.size(); i++)
        if (e[i].key == e[i - 1].key) return false;
    for (size_t lo = 0, hi; lo < e.size(); lo = hi) { /* the edges out of one vertex */
        std::uint64_t v = e[lo].key >> 32;
        for (hi = lo; hi < e.size() && e[hi].key >> 32 == v; hi++) {}
        std::uint64_t to = e[lo].key & 0xffffffffu;
        size_t steps = 0;
        do {
            auto it = std::lower_bound(e.begin() + lo, e.begin() + hi, edge{v << 32 | to, 0});
            if (it == e.begin() + hi || it->key != (v << 32 | to)) return false; /* open there */
            to = it->third;
            steps++;
        } while (to != (e[lo].key & 0xffffffffu) && steps <= hi - lo);
        if (steps != hi - lo) return false; /* more than one fan: a non-manifold vertex */
    }
    return true;
}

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
            membuf buf(data, len);
            std::istream is(&buf);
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

extern "C" int mp_geom_slicer_new(double **xyz, size_t nv, size_t **tri, size_t nt, int *closed, void **h,
                                  char *msg, size_t msglen) noexcept
{
    *h = nullptr;
    *closed = 0;
    int rc = mp_geom::guarded(
        [&]() {
            std::vector<std::array<std::size_t, 3>> faces;
            faces.reserve(nt);
            const size_t *t = *tri;
            for (size_t i = 0; i < nt; i++) { /* a triangle that repeats a vertex has no area (and loops
                                                 orient_polygon_soup forever: found by fuzz_mesh) */
                size_t a = t[3 * i], b = t[3 * i + 1], c = t[3 * i + 2];
                if (a != b && b != c && a != c) faces.push_back({a, b, c});
            }
            std::free(*tri), *tri = nullptr;
            std::vector<Point> pts(nv);
            const double *p = *xyz;
            for (size_t i = 0; i < nv; i++) pts[i] = Point(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
            std::free(*xyz), *xyz = nullptr;
            namespace PMP = CGAL::Polygon_mesh_processing;
            if (!is_oriented_mesh(faces, nv))
                PMP::orient_polygon_soup(pts, faces); /* may duplicate vertices on non-manifold edges */
            slicer *s = new slicer();
            try {
                PMP::polygon_soup_to_polygon_mesh(pts, faces, s->mesh);
                std::vector<Point>().swap(pts); /* the soup's memory back before the tree is built */
                std::vector<std::array<std::size_t, 3>>().swap(faces);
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
    std::free(*xyz), std::free(*tri); /* taken, whatever the outcome */
    *xyz = nullptr, *tri = nullptr;
    return rc;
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
