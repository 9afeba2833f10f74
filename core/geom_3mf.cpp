/*
 * geom_3mf.cpp - 3MF files (the format PrusaSlicer, Cura and Bambu Studio
 * write) read with lib3mf (Debian's lib3mf-dev, 1.8), into a triangle
 * soup.
 *
 * Implements mp_geom_3mf_read of geom.h.  Every build item is placed by
 * its transform; an object made of components is expanded, each component
 * by its own transform (to MP_GEOM_3MF_DEPTH levels); all objects go into
 * one soup (their layers' sections become regions).  The unit the file
 * declares comes back as mm per unit.  No exception leaves this file.
 */
#include "geom.h"
#include "geom_guard.hpp"

#include <Model/COM/NMR_DLLInterfaces.h>

#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

using namespace NMR;

/* x' = M x + t, as 3MF's row vectors times its matrix (MODELTRANSFORM's
 * fields: row r is the r-th output coordinate, column 3 the translation). */
struct Affine {
    double m[3][4];
};

Affine identity()
{
    Affine a{};
    for (int r = 0; r < 3; r++) a.m[r][r] = 1;
    return a;
}

Affine of(const MODELTRANSFORM &t)
{
    Affine a{};
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 4; c++) a.m[r][c] = t.m_fFields[r][c];
    return a;
}

/* a after b: x -> a(b(x)). */
Affine compose(const Affine &a, const Affine &b)
{
    Affine c{};
    for (int r = 0; r < 3; r++) {
        for (int k = 0; k < 3; k++) c.m[r][k] = a.m[r][0] * b.m[0][k] + a.m[r][1] * b.m[1][k] + a.m[r][2] * b.m[2][k];
        c.m[r][3] = a.m[r][0] * b.m[0][3] + a.m[r][1] * b.m[1][3] + a.m[r][2] * b.m[2][3] + a.m[r][3];
    }
    return c;
}

struct Soup {
    std::vector<double> xyz;
    std::vector<size_t> tri;
    size_t objects = 0;
};

/* Releases a lib3mf instance when it goes out of scope. */
struct Held {
    PLib3MFBase *p = nullptr;
    ~Held()
    {
        if (p) lib3mf_release(p);
    }
};

bool ok(LIB3MFRESULT r)
{
    return r == LIB3MF_OK;
}

const char *add_object(PLib3MFModelObjectResource *o, const Affine &t, int depth, Soup &s)
{
    if (depth > MP_GEOM_3MF_DEPTH) return "components nest deeper than the reader follows";
    BOOL mesh = false, comps = false;
    if (!ok(lib3mf_object_ismeshobject(o, &mesh)) || !ok(lib3mf_object_iscomponentsobject(o, &comps)))
        return "an object of unknown kind";
    if (mesh) {
        DWORD nv = 0, nt = 0;
        if (!ok(lib3mf_meshobject_getvertexcount(o, &nv)) || !ok(lib3mf_meshobject_gettrianglecount(o, &nt)))
            return "a mesh object without counts";
        std::vector<MODELMESHVERTEX> v(nv ? nv : 1);
        std::vector<MODELMESHTRIANGLE> f(nt ? nt : 1);
        DWORD got = 0;
        if (nv && !ok(lib3mf_meshobject_getvertices(o, v.data(), nv, &got))) return "a mesh object's vertices";
        if (nt && !ok(lib3mf_meshobject_gettriangleindices(o, f.data(), nt, &got))) return "a mesh object's triangles";
        size_t base = s.xyz.size() / 3;
        for (DWORD i = 0; i < nv; i++) {
            const float *p = v[i].m_fPosition;
            for (int r = 0; r < 3; r++) s.xyz.push_back(t.m[r][0] * p[0] + t.m[r][1] * p[1] + t.m[r][2] * p[2] + t.m[r][3]);
        }
        for (DWORD i = 0; i < nt; i++)
            for (int k = 0; k < 3; k++) {
                if (f[i].m_nIndices[k] >= nv) return "a triangle names a vertex the object does not have";
                s.tri.push_back(base + f[i].m_nIndices[k]);
            }
        s.objects++;
        return nullptr;
    }
    if (!comps) return nullptr; /* (other resources carry no geometry) */
    DWORD n = 0;
    if (!ok(lib3mf_componentsobject_getcomponentcount(o, &n))) return "a components object without its count";
    for (DWORD k = 0; k < n; k++) {
        PLib3MFModelComponent *c = nullptr;
        PLib3MFModelObjectResource *sub = nullptr;
        BOOL has = false;
        MODELTRANSFORM m;
        if (!ok(lib3mf_componentsobject_getcomponent(o, k, &c)) || !ok(lib3mf_component_getobjectresource(c, &sub)))
            return "a component without its object";
        Held hc{c}, hs{sub};
        Affine ct = identity();
        if (ok(lib3mf_component_hastransform(c, &has)) && has && ok(lib3mf_component_gettransform(c, &m))) ct = of(m);
        if (const char *e = add_object(sub, compose(t, ct), depth + 1, s)) return e;
    }
    return nullptr;
}

double unit_mm(DWORD u)
{
    switch (u) {
    case MODELUNIT_MICROMETER: return 1e-3;
    case MODELUNIT_CENTIMETER: return 10;
    case MODELUNIT_INCH: return 25.4;
    case MODELUNIT_FOOT: return 304.8;
    case MODELUNIT_METER: return 1000;
    default: return 1;
    }
}

template <class T> T *copy_out(const std::vector<T> &v)
{
    T *p = static_cast<T *>(std::malloc(sizeof(T) * (v.empty() ? 1 : v.size())));
    if (!p) throw std::bad_alloc();
    if (!v.empty()) std::memcpy(p, v.data(), sizeof(T) * v.size());
    return p;
}

} // namespace

extern "C" int mp_geom_3mf_read(const void *data, size_t len, double **xyz, size_t *nv, size_t **tri, size_t *nt,
                                double *mm_per_unit, size_t *objects, char *msg, size_t msglen) noexcept
{
    *xyz = nullptr, *tri = nullptr, *nv = *nt = *objects = 0, *mm_per_unit = 1;
    return mp_geom::guarded(
        [&]() -> int {
            PLib3MFModel *model = nullptr;
            if (!ok(lib3mf_createmodel(&model))) throw std::bad_alloc();
            Held hm{model};
            PLib3MFModelReader *reader = nullptr;
            if (!ok(lib3mf_model_queryreader(model, "3mf", &reader))) throw std::bad_alloc();
            Held hr{reader};
            std::vector<BYTE> buf(static_cast<const BYTE *>(data), static_cast<const BYTE *>(data) + len);
            if (!ok(lib3mf_reader_readfrombuffer(reader, buf.data(), buf.size()))) {
                mp_geom::set_msg(msg, msglen, "lib3mf cannot read it (not a valid 3MF package or model)");
                return MP_GEOM_EFAIL;
            }
            DWORD unit = MODELUNIT_MILLIMETER;
            lib3mf_model_getunit(model, &unit);
            PLib3MFModelBuildItemIterator *items = nullptr;
            if (!ok(lib3mf_model_getbuilditems(model, &items))) throw std::bad_alloc();
            Held hi{items};
            Soup s;
            BOOL more = false;
            while (ok(lib3mf_builditemiterator_movenext(items, &more)) && more) {
                PLib3MFModelBuildItem *item = nullptr;
                PLib3MFModelObjectResource *o = nullptr;
                if (!ok(lib3mf_builditemiterator_getcurrent(items, &item))) break;
                Held hb{item};
                if (!ok(lib3mf_builditem_getobjectresource(item, &o))) continue;
                Held ho{o};
                BOOL has = false;
                MODELTRANSFORM m;
                Affine t = identity();
                if (ok(lib3mf_builditem_hasobjecttransform(item, &has)) && has && ok(lib3mf_builditem_getobjecttransform(item, &m)))
                    t = of(m);
                if (const char *e = add_object(o, t, 0, s)) {
                    mp_geom::set_msg(msg, msglen, e);
                    return MP_GEOM_EFAIL;
                }
            }
            *xyz = copy_out(s.xyz);
            try {
                *tri = copy_out(s.tri);
            } catch (...) {
                std::free(*xyz);
                *xyz = nullptr;
                throw;
            }
            *nv = s.xyz.size() / 3, *nt = s.tri.size() / 3, *objects = s.objects, *mm_per_unit = unit_mm(unit);
            return MP_GEOM_OK;
        },
        msg, msglen, "reading a 3MF file");
}
