#pragma once
// A lock-free single-producer single-consumer ring of trivially copyable values.
//
// The producer (the control thread) never blocks in tryPush(): when the ring is full the
// value is dropped and counted. pushWait() is for unpaced (as-fast-as-possible) runs, where
// every sample must reach its consumer and back-pressure is what one wants.
//
// Threading: tryPush()/pushWait() from one producer thread, pop() from one consumer thread;
// drops()/size() from any thread. The buffer is allocated in the constructor only.

#include <atomic>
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
        const std::uint64_t tail = m_tail.load(std::memory_order_acquire);
        if (head - tail >= m_capacity) {
            m_drops.fetch_add(1, std::memory_order_relaxed);
            return false;
        }
        m_buffer[head & m_mask] = value;
        m_head.store(head + 1, std::memory_order_release);
        return true;
    }

    /// Waits (yielding) while full, unless abandon() was called by the consumer side.
    void pushWait(const T &value)
    {
        for (;;) {
            const std::uint64_t head = m_head.load(std::memory_order_relaxed);
            const std::uint64_t tail = m_tail.load(std::memory_order_acquire);
            if (head - tail < m_capacity) {
                m_buffer[head & m_mask] = value;
                m_head.store(head + 1, std::memory_order_release);
                return;
            }
            if (m_abandoned.load(std::memory_order_acquire)) {
                m_drops.fetch_add(1, std::memory_order_relaxed);
                return;
            }
            std::this_thread::yield();
        }
    }

    bool pop(T &out)
    {
        const std::uint64_t tail = m_tail.load(std::memory_order_relaxed);
        const std::uint64_t head = m_head.load(std::memory_order_acquire);
        if (tail == head)
            return false;
        out = m_buffer[tail & m_mask];
        m_tail.store(tail + 1, std::memory_order_release);
        return true;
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
    std::size_t m_capacity = 0, m_mask = 0;
    std::unique_ptr<T[]> m_buffer;
    alignas(64) std::atomic<std::uint64_t> m_head{0};
    alignas(64) std::atomic<std::uint64_t> m_tail{0};
    alignas(64) std::atomic<std::uint64_t> m_drops{0};
    std::atomic<bool> m_abandoned{false};
};

} // namespace riasmc
