#pragma once
// Replaces the global allocation functions by counting ones, for the tests that prove a
// real-time path never touches the heap: set g_counting, run the path, read g_allocations.
// To count one thread's allocations only, set g_countedThread and g_oneThread before
// g_counting. Every replaceable form is replaced, so that all of them pair malloc with free.
// Include it in exactly one translation unit of a test executable.

#include <atomic>
#include <cstdlib>
#include <new>
#include <thread>

static std::atomic<long> g_allocations{0};
static std::atomic<bool> g_counting{false};
static bool g_oneThread = false;        // written before g_counting is set
static std::thread::id g_countedThread; // with g_oneThread: the thread counted

static void *countedAlloc(std::size_t size)
{
    if (g_counting.load(std::memory_order_acquire) &&
        (!g_oneThread || std::this_thread::get_id() == g_countedThread))
        g_allocations.fetch_add(1, std::memory_order_relaxed);
    return std::malloc(size ? size : 1);
}
void *operator new(std::size_t size)
{
    if (void *p = countedAlloc(size))
        return p;
    throw std::bad_alloc();
}
void *operator new[](std::size_t size)
{
    if (void *p = countedAlloc(size))
        return p;
    throw std::bad_alloc();
}
void *operator new(std::size_t size, const std::nothrow_t &) noexcept
{
    return countedAlloc(size);
}
void *operator new[](std::size_t size, const std::nothrow_t &) noexcept
{
    return countedAlloc(size);
}
void operator delete(void *p) noexcept
{
    std::free(p);
}
void operator delete[](void *p) noexcept
{
    std::free(p);
}
void operator delete(void *p, std::size_t) noexcept
{
    std::free(p);
}
void operator delete[](void *p, std::size_t) noexcept
{
    std::free(p);
}
void operator delete(void *p, const std::nothrow_t &) noexcept
{
    std::free(p);
}
void operator delete[](void *p, const std::nothrow_t &) noexcept
{
    std::free(p);
}
