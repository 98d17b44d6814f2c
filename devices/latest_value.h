#pragma once
// LatestValue<T>: a wait-free single-producer / single-consumer "latest value" slot (a triple
// buffer). The writer publishes whole values; the reader takes the newest one and learns
// whether it is new since its last take. Values published in between are overwritten: this
// is a mailbox for the newest sample or command, not a queue.
//
// Three slots: the writer owns one ("back"), the reader owns one ("front"), the third is
// shared; an atomic byte holds the shared slot's index and a "fresh" bit. publish() fills the
// back slot and swaps it with the shared one (setting fresh); take() swaps the shared slot
// with the front one if fresh is set. Each side does one atomic exchange and never waits.
//
// Threading: exactly one writer thread and one reader thread; both are real-time safe (no
// allocation, no lock, no system call). T must be trivially copyable.

#include <atomic>
#include <cstdint>
#include <type_traits>

namespace riasmc::dev {

template <typename T> class LatestValue
{
    static_assert(std::is_trivially_copyable_v<T>, "LatestValue needs a trivially copyable T");

public:
    /// Writer: makes `value` the newest.
    void publish(const T &value)
    {
        m_slots[m_back] = value;
        const std::uint8_t previous = m_shared.exchange(static_cast<std::uint8_t>(m_back | kFresh),
                                                        std::memory_order_acq_rel);
        m_back = previous & kIndexMask;
    }

    /// Reader: copies the newest value into `out`; returns true if it was published since the
    /// previous take() (false: `out` is the same value as last time, or T{} if none yet).
    bool take(T &out)
    {
        if (!(m_shared.load(std::memory_order_acquire) & kFresh)) {
            out = m_slots[m_front];
            return false;
        }
        const std::uint8_t previous = m_shared.exchange(m_front, std::memory_order_acq_rel);
        m_front = previous & kIndexMask;
        out = m_slots[m_front];
        return true;
    }

    /// Reader: drops any fresh value (e.g. after a reconnect).
    void clear()
    {
        T discard;
        take(discard);
        m_slots[m_front] = T{};
    }

private:
    static constexpr std::uint8_t kFresh = 0x80;
    static constexpr std::uint8_t kIndexMask = 0x03;
    T m_slots[3] = {};
    std::atomic<std::uint8_t> m_shared{1};
    std::uint8_t m_back = 0;  // writer's slot
    std::uint8_t m_front = 2; // reader's slot
};

} // namespace riasmc::dev
