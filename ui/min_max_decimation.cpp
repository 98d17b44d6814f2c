#include "ui/min_max_decimation.h"

#include <algorithm>
#include <cmath>

namespace riasmc::ui {

void bucketEdges(const SeriesStore &store, double t0, double t1, int buckets,
                 std::vector<std::size_t> &edges)
{
    edges.clear();
    if (store.empty() || buckets < 1 || !(t1 > t0))
        return;
    std::size_t begin = store.lowerBound(t0);
    std::size_t end = store.lowerBound(t1);
    if (begin > 0)
        --begin;
    if (end < store.size())
        ++end;
    if (begin >= end)
        return;
    edges.reserve(static_cast<std::size_t>(buckets) + 1);
    edges.push_back(begin);
    const double width = (t1 - t0) / buckets;
    for (int b = 1; b < buckets; ++b) {
        const std::size_t e = std::clamp(store.lowerBound(t0 + b * width), edges.back(), end);
        if (e != edges.back())
            edges.push_back(e);
    }
    if (edges.back() != end)
        edges.push_back(end);
}

void decimateMinMax(const SeriesStore &store, int channel, const std::vector<std::size_t> &edges,
                    double scale, QList<QPointF> &out, double &yMin, double &yMax)
{
    out.clear();
    if (edges.size() < 2)
        return;
    out.reserve(static_cast<qsizetype>(2 * edges.size()));
    auto put = [&](std::size_t i, float v) {
        const double y = v * scale;
        out.append(QPointF(store.time(i), y));
        yMin = std::min(yMin, y);
        yMax = std::max(yMax, y);
    };
    for (std::size_t b = 0; b + 1 < edges.size(); ++b) {
        const std::size_t lo = edges[b], hi = edges[b + 1];
        if (hi - lo <= 2) {
            for (std::size_t i = lo; i < hi; ++i) {
                const float v = store.value(channel, i);
                if (std::isfinite(v))
                    put(i, v);
            }
            continue;
        }
        std::size_t iMin = hi, iMax = hi;
        float vMin = 0.0f, vMax = 0.0f;
        if (!store.minMax(channel, lo, hi, iMin, vMin, iMax, vMax))
            continue;
        if (iMin == iMax) {
            put(iMin, vMin);
        } else if (iMin < iMax) {
            put(iMin, vMin);
            put(iMax, vMax);
        } else {
            put(iMax, vMax);
            put(iMin, vMin);
        }
    }
}

} // namespace riasmc::ui
