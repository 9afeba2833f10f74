/*
 * oom_new.cpp - operator new for test_oom.c's failing allocator: the CGAL
 * objects' references to operator new are wrapped at link time, and a
 * failure throws std::bad_alloc as the real one would.
 */
#include <cstddef>
#include <new>

extern "C" int mp_oom_fail_now(int cxx);
extern "C" void mp_oom_count(long delta);
extern "C" void *__real__Znwm(std::size_t n);
extern "C" void *__real__Znam(std::size_t n);
extern "C" void *__wrap__Znwm(std::size_t n);
extern "C" void *__wrap__Znam(std::size_t n);
extern "C" void __real__ZdlPvm(void *p, std::size_t n);
extern "C" void __real__ZdaPv(void *p);
extern "C" void __wrap__ZdlPvm(void *p, std::size_t n);
extern "C" void __wrap__ZdaPv(void *p);
extern "C" void __real__ZdlPv(void *p);
extern "C" void __wrap__ZdlPv(void *p);

extern "C" void *__wrap__Znwm(std::size_t n)
{
    if (mp_oom_fail_now(1)) throw std::bad_alloc();
    void *p = __real__Znwm(n);
    mp_oom_count(1);
    return p;
}

extern "C" void *__wrap__Znam(std::size_t n)
{
    if (mp_oom_fail_now(1)) throw std::bad_alloc();
    void *p = __real__Znam(n);
    mp_oom_count(1);
    return p;
}

extern "C" void __wrap__ZdlPvm(void *p, std::size_t n)
{
    mp_oom_count(-(p != nullptr));
    __real__ZdlPvm(p, n);
}

extern "C" void __wrap__ZdaPv(void *p)
{
    mp_oom_count(-(p != nullptr));
    __real__ZdaPv(p);
}

extern "C" void __wrap__ZdlPv(void *p) /* unsized delete: CGAL uses it too */
{
    mp_oom_count(-(p != nullptr));
    __real__ZdlPv(p);
}
