#include "ui/axis_ticks.h"

#include <QValueAxis>
#include <algorithm>
#include <cmath>

namespace riasmc::ui {

/// 1-2-5 step giving about `target` intervals over span.
double niceStep(double span, int target)
{
    const double raw = span / std::max(1, target);
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    const double f = raw / mag;
    return (f <= 1.0 ? 1.0 : f <= 2.0 ? 2.0 : f <= 2.5 ? 2.5 : f <= 5.0 ? 5.0 : 10.0) * mag;
}

/// printf format with as many decimals as the step needs ("%.2f" for 0.01, "%.1f" for 2.5).
QString formatFor(double step)
{
    int decimals = 0;
    while (decimals < 12 && std::abs(step * std::pow(10.0, decimals) -
                                     std::round(step * std::pow(10.0, decimals))) > 1e-6)
        ++decimals;
    return QStringLiteral("%.") + QString::number(decimals) + QLatin1Char('f');
}

/// Ticks every step, anchored at 0, labelled with the decimals the step needs.
void setTicks(QValueAxis *axis, double step)
{
    if (!(step > 0) || !std::isfinite(step))
        return;
    if (axis->tickType() != QValueAxis::TicksDynamic)
        axis->setTickType(QValueAxis::TicksDynamic);
    if (axis->tickAnchor() != 0.0)
        axis->setTickAnchor(0.0);
    if (axis->tickInterval() != step) {
        axis->setTickInterval(step);
        axis->setLabelFormat(formatFor(step));
    }
}

/// Range widened to whole steps, ticks anchored at 0 (so that 0 reads "0", never 1e-17).
void setNiceRange(QValueAxis *axis, double lo, double hi, int target)
{
    const double step = niceStep(hi - lo, target);
    if (!(step > 0) || !std::isfinite(step)) {
        axis->setRange(lo, hi);
        return;
    }
    setTicks(axis, step);
    axis->setRange(std::floor(lo / step + 1e-9) * step, std::ceil(hi / step - 1e-9) * step);
}

} // namespace riasmc::ui
