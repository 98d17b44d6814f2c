#pragma once
// Value-axis ticks for the plots: a 1-2-5 step for a span, labels with the decimals the step
// needs, ticks anchored at 0 (0 reads "0", never 1e-17), a range widened to whole steps.
//
// Threading: GUI thread only (they change a QValueAxis).

#include <QString>

class QValueAxis;

namespace riasmc::ui {

/// 1-2-5 step giving about `target` intervals over span.
double niceStep(double span, int target);
/// printf format with as many decimals as the step needs ("%.2f" for 0.01, "%.1f" for 2.5).
QString formatFor(double step);
/// Ticks every step, anchored at 0, labelled with the decimals the step needs (a step that is
/// not a positive finite number changes nothing).
void setTicks(QValueAxis *axis, double step);
/// Range widened to whole steps, ticks anchored at 0.
void setNiceRange(QValueAxis *axis, double lo, double hi, int target);

} // namespace riasmc::ui
