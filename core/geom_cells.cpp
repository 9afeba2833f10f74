/*
 * geom_cells.cpp - exact final cells with CGAL.
 *
 * Implements mp_geom_cells() from geom.h: the Voronoi cell of each robot
 * site is built by clipping a box with the bisector half-planes in exact
 * arithmetic (Epeck), so neighbouring cells share their edges exactly and
 * the cells tile the box; each cell is then intersected with the layer with
 * CGAL's Boolean set operations.  The cells therefore partition the layer
 * exactly and their areas sum to the layer area up to the final rounding.
 * No exception leaves this file.
 */
#include "geom.h"
#include "geom_guard.hpp"

#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_set_2.h>
#include <CGAL/Polygon_with_holes_2.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <new>
#include <vector>

namespace {

typedef CGAL::Exact_predicates_exact_constructions_kernel K;
typedef K::Point_2 Point;
typedef K::FT FT;
typedef CGAL::Polygon_2<K> Polygon;
typedef CGAL::Polygon_with_holes_2<K> PolygonWH;
typedef CGAL::Polygon_set_2<K> PolygonSet;

/* Builds the exact polygon set of a layer shape. */
PolygonSet layer_set(const mp_geom_shape *s)
{
    PolygonSet set;
    size_t ring = 0, pt = 0;
    for (size_t p = 0; p < s->npolys; p++) {
        Polygon outer;
        std::vector<Polygon> holes;
        for (size_t r = 0; r < s->poly_nrings[p]; r++, ring++) {
            Polygon poly;
            for (size_t k = 0; k < s->ring_len[ring]; k++, pt++)
                poly.push_back(Point(s->xy[2 * pt], s->xy[2 * pt + 1]));
            if (r == 0)
                outer = poly;
            else
                holes.push_back(poly);
        }
        set.join(PolygonWH(outer, holes.begin(), holes.end()));
    }
    return set;
}

/* Clips the convex polygon cell (counter-clockwise) to the half-plane of
 * points at least as close to a as to b. */
std::vector<Point> clip(const std::vector<Point> &cell, const Point &a, const Point &b)
{
    std::vector<Point> out;
    K::Line_2 bis = CGAL::bisector(a, b); /* a on its positive side */
    size_t n = cell.size();
    for (size_t i = 0; i < n; i++) {
        const Point &p = cell[i], &q = cell[(i + 1) % n];
        CGAL::Oriented_side sp = bis.oriented_side(p), sq = bis.oriented_side(q);
        if (sp != CGAL::ON_NEGATIVE_SIDE) out.push_back(p);
        if ((sp == CGAL::ON_POSITIVE_SIDE && sq == CGAL::ON_NEGATIVE_SIDE) ||
            (sp == CGAL::ON_NEGATIVE_SIDE && sq == CGAL::ON_POSITIVE_SIDE)) {
            auto x = CGAL::intersection(K::Segment_2(p, q), bis);
            if (const Point *ip = boost::get<Point>(&*x)) out.push_back(*ip);
        }
    }
    return out;
}

/* Appends the rings of pwh to the flat vectors of a shape. */
void append_pwh(const PolygonWH &pwh, std::vector<double> &xy, std::vector<size_t> &rl,
                std::vector<size_t> &pr, FT &area)
{
    const Polygon &o = pwh.outer_boundary();
    for (auto v = o.vertices_begin(); v != o.vertices_end(); ++v) {
        xy.push_back(CGAL::to_double(v->x()));
        xy.push_back(CGAL::to_double(v->y()));
    }
    rl.push_back(o.size());
    area += o.area();
    size_t nr = 1;
    for (auto h = pwh.holes_begin(); h != pwh.holes_end(); ++h, ++nr) {
        for (auto v = h->vertices_begin(); v != h->vertices_end(); ++v) {
            xy.push_back(CGAL::to_double(v->x()));
            xy.push_back(CGAL::to_double(v->y()));
        }
        rl.push_back(h->size());
        area += h->area();
    }
    pr.push_back(nr);
}

template <class T> T *copy_out(const std::vector<T> &v)
{
    T *p = (T *)std::malloc(sizeof(T) * (v.size() ? v.size() : 1));
    if (!p) throw std::bad_alloc();
    std::copy(v.begin(), v.end(), p);
    return p;
}

/* Fills cell from the polygons of set. */
void shape_out(const PolygonSet &set, mp_geom_shape *cell)
{
    std::vector<PolygonWH> parts;
    set.polygons_with_holes(std::back_inserter(parts));
    std::vector<double> xy;
    std::vector<size_t> rl, pr;
    FT area = 0;
    for (const PolygonWH &p : parts) append_pwh(p, xy, rl, pr, area);
    cell->xy = copy_out(xy);
    cell->npts = xy.size() / 2;
    cell->ring_len = copy_out(rl);
    cell->nrings = rl.size();
    cell->poly_nrings = copy_out(pr);
    cell->npolys = pr.size();
    cell->area = CGAL::to_double(area);
}

int cells_body(const mp_geom_shape *layer, const double *sites, size_t n, mp_geom_shape *cells)
{
    PolygonSet lay = layer_set(layer);
    double x0 = layer->xy[0], x1 = x0, y0 = layer->xy[1], y1 = y0;
    for (size_t i = 0; i < layer->npts; i++) {
        x0 = std::min(x0, layer->xy[2 * i]);
        x1 = std::max(x1, layer->xy[2 * i]);
        y0 = std::min(y0, layer->xy[2 * i + 1]);
        y1 = std::max(y1, layer->xy[2 * i + 1]);
    }
    double pad = std::max(x1 - x0, y1 - y0) + 1.0;
    std::vector<Point> box = {Point(x0 - pad, y0 - pad), Point(x1 + pad, y0 - pad),
                              Point(x1 + pad, y1 + pad), Point(x0 - pad, y1 + pad)};
    std::vector<Point> site(n);
    for (size_t i = 0; i < n; i++) site[i] = Point(sites[2 * i], sites[2 * i + 1]);
    for (size_t i = 0; i < n; i++) {
        /* Nearest sites first; stop once no farther site can cut the cell. */
        std::vector<std::pair<double, size_t>> by_dist;
        for (size_t j = 0; j < n; j++) {
            if (j == i) continue;
            double dx = sites[2 * j] - sites[2 * i], dy = sites[2 * j + 1] - sites[2 * i + 1];
            by_dist.push_back({std::sqrt(dx * dx + dy * dy), j});
        }
        std::sort(by_dist.begin(), by_dist.end());
        std::vector<Point> cell = box;
        for (const auto &dj : by_dist) {
            double reach = 0;
            for (const Point &p : cell) {
                double dx = CGAL::to_double(p.x()) - sites[2 * i];
                double dy = CGAL::to_double(p.y()) - sites[2 * i + 1];
                reach = std::max(reach, std::sqrt(dx * dx + dy * dy));
            }
            if (dj.first > 2.0 * reach * (1.0 + 1e-9) + 1e-9) break;
            cell = clip(cell, site[i], site[dj.second]);
        }
        PolygonSet r(lay);
        r.intersection(Polygon(cell.begin(), cell.end()));
        shape_out(r, &cells[i]);
    }
    return MP_GEOM_OK;
}

} // namespace

extern "C" void mp_geom_shape_free(mp_geom_shape *s) noexcept
{
    if (!s) return;
    std::free(s->xy);
    std::free(s->ring_len);
    std::free(s->poly_nrings);
    s->xy = nullptr;
    s->ring_len = s->poly_nrings = nullptr;
    s->npts = s->nrings = s->npolys = 0;
}

extern "C" int mp_geom_cells(const mp_geom_shape *layer, const double *sites, size_t n,
                             mp_geom_shape *cells, char *msg, size_t msglen) noexcept
{
    int rc = mp_geom::guarded([&] { return cells_body(layer, sites, n, cells); }, msg, msglen,
                              "the cell clipping");
    if (rc != MP_GEOM_OK)
        for (size_t i = 0; i < n; i++) mp_geom_shape_free(&cells[i]);
    return rc;
}
