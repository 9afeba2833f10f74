/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * geom_guard.hpp - the one wrapper around every C entry point of the CGAL
 * files (C++ only, no CGAL include): runs the body and turns any exception
 * into a geom.h code with its message copied out.  CGAL's failures
 * (CGAL::Failure_exception and its precondition/assertion kinds) derive
 * from std::logic_error.
 */
#ifndef MP_GEOM_GUARD_HPP
#define MP_GEOM_GUARD_HPP

#include <cstdio>
#include <exception>
#include <new>
#include <stdexcept>

#include "geom.h"

namespace mp_geom {

/* Copies text into msg (always NUL-terminated). */
inline void set_msg(char *msg, size_t len, const char *text)
{
    if (msg && len) std::snprintf(msg, len, "%s", text);
}

/* Runs body() (returning a geom.h code); what names the operation in
 * messages for exceptions that carry none. */
template <class F> int guarded(F body, char *msg, size_t len, const char *what) noexcept
{
    try {
        return body();
    } catch (const std::bad_alloc &) {
        char buf[128];
        std::snprintf(buf, sizeof buf, "out of memory in %s", what);
        set_msg(msg, len, buf);
        return MP_GEOM_ENOMEM;
    } catch (const std::logic_error &e) {
        set_msg(msg, len, e.what());
        return MP_GEOM_EFAIL;
    } catch (const std::exception &e) {
        set_msg(msg, len, e.what());
        return MP_GEOM_EINTERNAL;
    } catch (...) {
        char buf[128];
        std::snprintf(buf, sizeof buf, "unknown C++ exception in %s", what);
        set_msg(msg, len, buf);
        return MP_GEOM_EINTERNAL;
    }
}

} // namespace mp_geom

#endif
