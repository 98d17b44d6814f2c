#include "core/reference.h"

#include <algorithm>
#include <cmath>

namespace riasmc {

Reference Reference::paperSquare()
{
    Reference r;
    r.m_kind = Kind::PaperSquare;
    return r;
}

Reference Reference::constant(double value)
{
    Reference r;
    r.m_kind = Kind::Constant;
    r.m_value = value;
    return r;
}

Reference Reference::steps(std::vector<std::pair<double, double>> schedule)
{
    Reference r;
    r.m_kind = schedule.empty() ? Kind::Constant : Kind::Steps;
    std::stable_sort(schedule.begin(), schedule.end(),
                     [](const auto &a, const auto &b) { return a.first < b.first; });
    r.m_schedule = std::move(schedule);
    return r;
}

double Reference::at(long k, double t) const
{
    switch (m_kind) {
    case Kind::PaperSquare: {
        const long phase = ((k % 200) + 200) % 200;
        return ((phase > 0 && phase <= 50) || (phase > 100 && phase <= 150)) ? 1.0 : -1.0;
    }
    case Kind::Steps: {
        // Small schedules: a linear scan from the back keeps this branch-light and alloc-free.
        // A tiny tolerance keeps a breakpoint that falls exactly on a sample time (k * Ts,
        // not exactly representable) from slipping to the next sample.
        const double tol = 1e-9 * std::max(1.0, std::abs(t));
        for (auto it = m_schedule.rbegin(); it != m_schedule.rend(); ++it)
            if (it->first <= t + tol)
                return it->second;
        return m_schedule.front().second;
    }
    case Kind::Constant:
        break;
    }
    return m_value;
}

} // namespace riasmc
