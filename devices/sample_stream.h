#pragma once
// SampleStream<T>: the measurements of a device that samples on its own clock, handed from
// its I/O thread to the control thread in order, with a blocking wait for the next one.
//
// A LatestValue (latest_value.h) keeps only the newest value: when two measurements reach
// the host between two control cycles (the link bunched them, or the loop woke late) the
// first is overwritten, and the controller never sees that sample. A control loop clocked by
// the device's samples wants every one, in order: cycle k is sample k. So this is a ring of
// kSlots that the writer overwrites (it never waits and never fails), and a reader that takes
// the values one by one. A reader that fell more than kMaxBacklog behind (nobody read for a
// while: the device streams before the run starts) jumps to the newest value, and the values
// passed over are counted as skipped: the backlog, and so the age of what the reader gets,
// stays bounded. After clear() (the start of a run) the first take() is the newest value and
// counts nothing: the values before it were not the reader's to take.
//
// wait(untilNs) blocks the reader (a futex on the publish counter, CLOCK_MONOTONIC absolute
// deadline) until a value it has not taken is there, or until the deadline. publish() wakes
// it (one futex system call, only while a reader waits).
//
// Each slot is a seqlock over words: the writer marks the slot odd, writes the words, marks
// it even with the value's number; the reader copies the words and checks that the mark did
// not change meanwhile (else the writer lapped it: it jumps ahead). Every access is atomic,
// so there is no data race in the C++ sense.
//
// Threading: one writer thread, one reader thread; both real-time safe (no allocation, no
// lock; the reader's wait and the writer's wake-up are the only system calls).

#include <atomic>
#include <climits>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <linux/futex.h>
#include <sys/syscall.h>
#include <type_traits>
#include <unistd.h>

namespace riasmc::dev {

template <typename T> class SampleStream
{
    static_assert(std::is_trivially_copyable_v<T>, "SampleStream needs a trivially copyable T");

public:
    static constexpr std::uint64_t kSlots = 16;
    /// A reader this far behind (40 ms at 200 Hz: a link that held frames back and
    /// delivers them at once) takes them in order; further behind, it jumps to the newest.
    static constexpr std::uint64_t kMaxBacklog = 8;

    /// Writer: appends value, which arrived at atNs (CLOCK_MONOTONIC); never blocks (the
    /// oldest slot is overwritten).
    void publish(const T &value, std::int64_t atNs)
    {
        const std::uint64_t n = m_published.load(std::memory_order_relaxed);
        Slot &slot = m_slots[n % kSlots];
        slot.mark.store(2 * n + 1, std::memory_order_relaxed);
        slot.atNs.store(atNs, std::memory_order_relaxed);
        std::atomic_thread_fence(std::memory_order_release);
        std::uint64_t words[kWords] = {};
        std::memcpy(words, &value, sizeof(T));
        for (std::size_t i = 0; i < kWords; ++i)
            slot.words[i].store(words[i], std::memory_order_relaxed);
        slot.mark.store(2 * n + 2, std::memory_order_release);
        m_published.store(n + 1, std::memory_order_release);
        m_futex.fetch_add(1, std::memory_order_seq_cst);
        if (m_waiting.load(std::memory_order_seq_cst))
            syscall(SYS_futex, reinterpret_cast<std::uint32_t *>(&m_futex), FUTEX_WAKE_PRIVATE,
                    INT_MAX, nullptr, nullptr, 0);
    }

    /// Reader: the next value not yet taken; true if there was one (out is then that value),
    /// false if none is new (out is the last value taken, or T{} before any).
    bool take(T &out)
    {
        for (;;) {
            const std::uint64_t published = m_published.load(std::memory_order_acquire);
            if (m_next >= published) {
                out = m_last;
                return false;
            }
            if (!m_primed) {
                // The first take after clear(): the newest value, nothing counted (what came
                // before it, nobody was reading yet).
                m_next = published - 1;
                m_primed = true;
            } else if (published - m_next > kMaxBacklog) {
                m_skipped.fetch_add(published - 1 - m_next, std::memory_order_relaxed);
                m_next = published - 1;
            }
            Slot &slot = m_slots[m_next % kSlots];
            const std::uint64_t mark = slot.mark.load(std::memory_order_acquire);
            std::uint64_t words[kWords];
            for (std::size_t i = 0; i < kWords; ++i)
                words[i] = slot.words[i].load(std::memory_order_relaxed);
            std::atomic_thread_fence(std::memory_order_acquire);
            if (mark != 2 * m_next + 2 || slot.mark.load(std::memory_order_relaxed) != mark)
                continue; // lapped by the writer meanwhile: jump ahead (counted above)
            std::memcpy(&m_last, words, sizeof(T));
            ++m_next;
            out = m_last;
            return true;
        }
    }

    /// Reader: when the value take() returns next arrived (CLOCK_MONOTONIC ns; 0 if none is
    /// there). A statistic: a writer that laps the reader meanwhile changes it.
    std::int64_t nextArrivalNs() const
    {
        if (!available())
            return 0;
        std::uint64_t next = m_next;
        const std::uint64_t published = m_published.load(std::memory_order_acquire);
        if (!m_primed || published - next > kMaxBacklog)
            next = published - 1;
        return m_slots[next % kSlots].atNs.load(std::memory_order_relaxed);
    }

    /// Reader: whether a value not yet taken is there.
    bool available() const { return m_published.load(std::memory_order_acquire) > m_next; }

    /// Reader: blocks until available() or until untilNs (CLOCK_MONOTONIC, ns) has passed.
    /// Returns available().
    bool wait(std::int64_t untilNs)
    {
        for (;;) {
            const std::uint32_t seen = m_futex.load(std::memory_order_acquire);
            if (available())
                return true;
            timespec now{};
            clock_gettime(CLOCK_MONOTONIC, &now);
            const std::int64_t nowNs =
                static_cast<std::int64_t>(now.tv_sec) * 1000000000 + now.tv_nsec;
            if (nowNs >= untilNs)
                return false;
            const timespec until{static_cast<time_t>(untilNs / 1000000000),
                                 static_cast<long>(untilNs % 1000000000)};
            m_waiting.store(true, std::memory_order_seq_cst);
            if (!available()) // FUTEX_WAIT_BITSET: an absolute deadline, CLOCK_MONOTONIC
                syscall(SYS_futex, reinterpret_cast<std::uint32_t *>(&m_futex),
                        FUTEX_WAIT_BITSET_PRIVATE, seen, &until, nullptr, FUTEX_BITSET_MATCH_ANY);
            m_waiting.store(false, std::memory_order_relaxed);
        }
    }

    /// Reader (or the owner while no reader runs): forgets every value so far; the next
    /// take() returns the newest value then and counts none as skipped (the start of a run).
    /// Until then take() repeats the last value taken, or T{} with forgetLast (a reconnect).
    void clear(bool forgetLast = false)
    {
        m_next = m_published.load(std::memory_order_acquire);
        m_primed = false;
        if (forgetLast)
            m_last = T{};
    }

    /// Values the reader passed over (any thread).
    std::uint64_t skipped() const { return m_skipped.load(std::memory_order_relaxed); }
    void resetSkipped() { m_skipped.store(0, std::memory_order_relaxed); }

private:
    static constexpr std::size_t kWords = (sizeof(T) + 7) / 8;
    struct Slot
    {
        std::atomic<std::uint64_t> mark{0};
        std::atomic<std::int64_t> atNs{0};
        std::atomic<std::uint64_t> words[kWords] = {};
    };
    static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t) &&
                      std::atomic<std::uint32_t>::is_always_lock_free,
                  "the futex word is a plain 32-bit integer");

    Slot m_slots[kSlots];
    alignas(64) std::atomic<std::uint64_t> m_published{0};
    std::atomic<std::uint32_t> m_futex{0};
    std::atomic<bool> m_waiting{false};
    alignas(64) std::uint64_t m_next = 0; // reader
    T m_last{};                           // reader
    bool m_primed = false;                // reader: a value was taken since clear()
    std::atomic<std::uint64_t> m_skipped{0};
};

} // namespace riasmc::dev
