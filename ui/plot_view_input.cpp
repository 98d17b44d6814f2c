// The plot's user input: the wheel zooms the time axis (with Shift the value axis), a drag
// with the right or middle button pans, a rubber band zooms, a double click asks to fit, the
// arrow, + and - keys pan and zoom, End asks to follow the run again. Live or paused (a
// scope's way); a range change is the user's only inside these handlers (UserInput), never
// when the dashboard or Qt Charts re-range an axis.
#include "ui/plot_view.h"

#include <QChart>
#include <QKeyEvent>
#include <QMouseEvent>
#include <QValueAxis>
#include <QWheelEvent>

namespace riasmc::ui {

void PlotView::onTimeRangeChanged(double t0, double t1)
{
    // Only the user's wheel, drag and keys: not refresh() (the dashboard's range), nor Qt
    // Charts re-ranging an axis as traces are attached (a new run's configure()).
    if (m_settingRange || !m_userInput)
        return;
    emit userRangeChanged(t0, t1);
}

void PlotView::wheelEvent(QWheelEvent *event)
{
    // Live or paused, the wheel zooms here and goes no further (never to a field around).
    event->accept();
    if (event->angleDelta().y() == 0)
        return;
    const UserInput input(m_userInput);
    const double factor = event->angleDelta().y() > 0 ? 0.8 : 1.25;
    if (event->modifiers() & Qt::ShiftModifier) {
        const double mid = 0.5 * (m_valueAxis->min() + m_valueAxis->max());
        const double half = 0.5 * (m_valueAxis->max() - m_valueAxis->min()) * factor;
        m_valueAxis->setRange(mid - half, mid + half);
    } else {
        const double at = timeAt(event->position().x());
        const double t0 = at - (at - m_timeAxis->min()) * factor;
        const double t1 = at + (m_timeAxis->max() - at) * factor;
        m_timeAxis->setRange(t0, t1);
    }
}

void PlotView::mousePressEvent(QMouseEvent *event)
{
    if (event->button() == Qt::RightButton || event->button() == Qt::MiddleButton) {
        m_panning = true;
        m_panFrom = event->position();
        event->accept();
        return;
    }
    QChartView::mousePressEvent(event);
}

void PlotView::mouseMoveEvent(QMouseEvent *event)
{
    if (m_panning) {
        const QPointF d = event->position() - m_panFrom;
        m_panFrom = event->position();
        const UserInput input(m_userInput);
        chart()->scroll(-d.x(), d.y());
        event->accept();
        return;
    }
    if (chart()->plotArea().contains(event->position()))
        emit cursorMoved(timeAt(event->position().x()));
    QChartView::mouseMoveEvent(event);
}

void PlotView::mouseReleaseEvent(QMouseEvent *event)
{
    if (m_panning) {
        m_panning = false;
        event->accept();
        return;
    }
    // The right button of the rubber band would zoom out: panning owns it here.
    if (event->button() == Qt::RightButton) {
        event->accept();
        return;
    }
    const UserInput input(m_userInput); // the rubber band's zoom
    QChartView::mouseReleaseEvent(event);
}

void PlotView::mouseDoubleClickEvent(QMouseEvent *event)
{
    emit fitRequested();
    event->accept();
}

void PlotView::keyPressEvent(QKeyEvent *event)
{
    const UserInput input(m_userInput);
    const double step = chart()->plotArea().width() / 10.0;
    switch (event->key()) {
    case Qt::Key_Left:
        chart()->scroll(-step, 0);
        break;
    case Qt::Key_Right:
        chart()->scroll(step, 0);
        break;
    case Qt::Key_Plus:
        chart()->zoom(1.25);
        break;
    case Qt::Key_Minus:
        chart()->zoom(0.8);
        break;
    case Qt::Key_End:
        emit followRequested();
        break;
    default:
        QChartView::keyPressEvent(event);
        return;
    }
    event->accept();
}

} // namespace riasmc::ui
