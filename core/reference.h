#pragma once
// Reference signals y*(k). Built off the loop; at() is real-time safe.
//
//  - paper-square: y* = 1 for 0 < k <= 50 and 100 < k <= 150, -1 otherwise, repeating
//    every 200 samples (paper Section V; identical to the paper on k = 0..200);
//  - steps: a schedule of (time, value) pairs, the value of the last pair with time <= t
//    (the first value before the first time);
//  - constant.

#include <string>
#include <utility>
#include <vector>

namespace riasmc {

class Reference
{
public:
    enum class Kind
    {
        PaperSquare,
        Steps,
        Constant
    };

    static Reference paperSquare();
    static Reference constant(double value);
    /// Pairs (t in seconds, value), sorted by time (sorted here if not).
    static Reference steps(std::vector<std::pair<double, double>> schedule);

    double at(long k, double t) const;
    Kind kind() const { return m_kind; }
    const std::vector<std::pair<double, double>> &schedule() const { return m_schedule; }

private:
    Kind m_kind = Kind::Constant;
    double m_value = 0.0;
    std::vector<std::pair<double, double>> m_schedule;
};

} // namespace riasmc
