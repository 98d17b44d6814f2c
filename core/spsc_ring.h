#pragma once
// A lock-free single-producer single-consumer ring of trivially copyable values.
//
// The producer (the control thread) never blocks in tryPush(): when the ring is full the
// value is dropped and counted. pushWait() is for unpaced (as-fast-as-possible) runs, where
// every sample must reach its consumer and back-pressure is what one wants: when the ring is
// full it yields a few times, then sleeps in short naps until the consumer has emptied half
// of it (a waiting producer leaves the CPU to the consumer it waits for).
//
// Each side keeps its own copy of the other side's index and reads the shared one only when
// its copy says full (producer) or empty (consumer): the index cache lines do not travel
// between the cores with every value. consume() hands a batch to the consumer in place (no
// copy of the values) and releases the whole batch with one store.
//
// Threading: tryPush()/pushWait() from one producer thread, pop()/consume() from one consumer
// thread; drops()/size() from any thread. The buffer is allocated in the constructor only.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <thread>
#include <type_traits>

namespace riasmc {

template <typename T> class SpscRing
{
    static_assert(std::is_trivially_copyable_v<T>, "ring values are copied with memcpy semantics");

public:
    /// capacity is rounded up to a power of two.
    explicit SpscRing(std::size_t capacity)
    {
        std::size_t c = 1;
        while (c < capacity)
            c <<= 1;
        m_capacity = c;
        m_mask = c - 1;
        m_buffer = std::make_unique<T[]>(c);
    }

    std::size_t capacity() const { return m_capacity; }

    /// Real-time safe. False (and counted) when full.
    bool tryPush(const T &value)
    {
        const std::uint64_t head = m_head.load(std::memory_order_relaxed);
        if (head - m_tailCache >= m_capacity) {
            m_tailCache = m_tail.load(std::memory_order_acquire);
            if (head - m_tailCache >= m_capacity) {
                m_drops.fetch_add(1, std::memory_order_relaxed);
                return false;
            }
        }
        m_buffer[head & m_mask] = value;
        m_head.store(head + 1, std::memory_order_release);
        return true;
    }

    /// Waits while full (see above), unless abandon() was called by the consumer side.
    void pushWait(const T &value)
    {
        const std::uint64_t head = m_head.load(std::memory_order_relaxed);
        if (head - m_tailCache >= m_capacity) {
            m_tailCache = m_tail.load(std::memory_order_acquire);
            if (head - m_tailCache >= m_capacity && !waitForRoom(head)) {
                m_drops.fetch_add(1, std::memory_order_relaxed);
                return;
            }
        }
        m_buffer[head & m_mask] = value;
        m_head.store(head + 1, std::memory_order_release);
    }

    bool pop(T &out)
    {
        const std::uint64_t tail = m_tail.load(std::memory_order_relaxed);
        if (tail == m_headCache) {
            m_headCache = m_head.load(std::memory_order_acquire);
            if (tail == m_headCache)
                return false;
        }
        out = m_buffer[tail & m_mask];
        m_tail.store(tail + 1, std::memory_order_release);
        return true;
    }

    /// Consumer: calls f(const T &) on up to max values in order, in place, and releases
    /// them together; returns how many. f must not keep the reference.
    template <typename F> std::size_t consume(F &&f, std::size_t max = ~std::size_t(0))
    {
        const std::uint64_t tail = m_tail.load(std::memory_order_relaxed);
        if (tail == m_headCache)
            m_headCache = m_head.load(std::memory_order_acquire);
        const std::uint64_t available = m_headCache - tail;
        const std::uint64_t n = available < max ? available : max;
        for (std::uint64_t i = 0; i < n; ++i)
            f(static_cast<const T &>(m_buffer[(tail + i) & m_mask]));
        if (n > 0)
            m_tail.store(tail + n, std::memory_order_release);
        return static_cast<std::size_t>(n);
    }

    std::size_t size() const
    {
        return static_cast<std::size_t>(m_head.load(std::memory_order_acquire) -
                                        m_tail.load(std::memory_order_acquire));
    }
    std::uint64_t drops() const { return m_drops.load(std::memory_order_relaxed); }
    std::uint64_t pushed() const { return m_head.load(std::memory_order_relaxed); }
    /// The consumer is gone: pushWait() stops waiting.
    void abandon() { m_abandoned.store(true, std::memory_order_release); }

private:
    /// Producer, ring full at head: true once half of it is free, false when abandoned.
    bool waitForRoom(std::uint64_t head)
    {
        for (int round = 0;; ++round) {
            if (m_abandoned.load(std::memory_order_acquire))
                return false;
            if (round < 8) {
                std::this_thread::yield();
            } else {
                // A consumer that needs longer (a recorder formatting rows, a GUI draining
                // on its timer) gets the CPU: 50 us naps, and the producer goes on when half
                // the ring is free, so that it does not wake for every value taken.
                std::this_thread::sleep_for(std::chrono::microseconds(50));
            }
            m_tailCache = m_tail.load(std::memory_order_acquire);
            const std::uint64_t used = head - m_tailCache;
            if (round < 8 ? used < m_capacity : used <= m_capacity / 2)
                return true;
        }
    }

    std::size_t m_capacity = 0, m_mask = 0;
    std::unique_ptr<T[]> m_buffer;
    alignas(64) std::atomic<std::uint64_t> m_head{0};
    std::uint64_t m_tailCache = 0; ///< producer's copy of m_tail
    alignas(64) std::atomic<std::uint64_t> m_tail{0};
    std::uint64_t m_headCache = 0; ///< consumer's copy of m_head
    alignas(64) std::atomic<std::uint64_t> m_drops{0};
    std::atomic<bool> m_abandoned{false};
};

} // namespace riasmc
