/*
 * oom_new.cpp - the global operator new and delete replaced for
 * test_oom.c's failing allocator (the C++ standard's replaceable
 * allocation functions).  A replacement in the executable serves every
 * C++ allocation of the process, the shared libraries' too: CGAL's
 * (header code in our objects) and Clipper's (libpolyclipping.so), so the
 * injection reaches inside them.  A failure throws std::bad_alloc as the
 * real one would; the blocks come from the real malloc (test_oom.c wraps
 * the C allocators), so that a failure is counted once.
 */
#include <cstddef>
#include <new>

extern "C" int mp_oom_fail_now(int cxx);
extern "C" void mp_oom_count(long delta);
extern "C" void *__real_malloc(std::size_t n);
extern "C" void __real_free(void *p);

static void *take(std::size_t n)
{
    if (mp_oom_fail_now(1)) throw std::bad_alloc();
    void *p = __real_malloc(n ? n : 1);
    if (!p) throw std::bad_alloc();
    mp_oom_count(1);
    return p;
}

static void give(void *p) noexcept
{
    if (!p) return;
    mp_oom_count(-1);
    __real_free(p);
}

void *operator new(std::size_t n)
{
    return take(n);
}

void *operator new[](std::size_t n)
{
    return take(n);
}

void *operator new(std::size_t n, const std::nothrow_t &) noexcept
{
    try {
        return take(n);
    } catch (...) {
        return nullptr;
    }
}

void *operator new[](std::size_t n, const std::nothrow_t &) noexcept
{
    try {
        return take(n);
    } catch (...) {
        return nullptr;
    }
}

void operator delete(void *p) noexcept
{
    give(p);
}

void operator delete[](void *p) noexcept
{
    give(p);
}

void operator delete(void *p, std::size_t) noexcept
{
    give(p);
}

void operator delete[](void *p, std::size_t) noexcept
{
    give(p);
}

void operator delete(void *p, const std::nothrow_t &) noexcept
{
    give(p);
}

void operator delete[](void *p, const std::nothrow_t &) noexcept
{
    give(p);
}
