#include "ui/operator_guard.h"

#include <QAbstractButton>
#include <QAbstractSlider>
#include <QAbstractSpinBox>
#include <QApplication>
#include <QComboBox>
#include <QKeyEvent>
#include <QMouseEvent>
#include <QScrollBar>
#include <QWheelEvent>
#include <QWidget>
#include <QWindow>

namespace riasmc::ui {

OperatorGuard::OperatorGuard(QObject *parent) : QObject(parent)
{
    qApp->installEventFilter(this);
}

OperatorGuard::~OperatorGuard()
{
    if (qApp)
        qApp->removeEventFilter(this);
}

void OperatorGuard::setEStopButton(QAbstractButton *button)
{
    m_eStopButton = button;
}

bool OperatorGuard::isWheelEditable(const QWidget *w)
{
    if (!w)
        return false;
    if (qobject_cast<const QAbstractSpinBox *>(w) || qobject_cast<const QComboBox *>(w))
        return true;
    return qobject_cast<const QAbstractSlider *>(w) && !qobject_cast<const QScrollBar *>(w);
}

bool OperatorGuard::overEStop(const QPoint &global) const
{
    const QRect button(m_eStopButton->mapToGlobal(QPoint(0, 0)), m_eStopButton->size());
    if (!button.contains(global))
        return false;
    // Not where another window of the application (a dialog) covers it; a pop-up (menu,
    // combo list) that holds the mouse does not count: the press is the operator's.
    const QWidget *own = m_eStopButton->window();
    for (const QWidget *top : QApplication::topLevelWidgets()) {
        if (top == own || !top->isVisible() || top->isMinimized())
            continue;
        const Qt::WindowType type = top->windowType();
        if (type == Qt::Popup || type == Qt::ToolTip)
            continue;
        if (top->frameGeometry().contains(global) && top->isActiveWindow())
            return false;
    }
    return true;
}

bool OperatorGuard::eventFilter(QObject *watched, QEvent *event)
{
    switch (event->type()) {
    case QEvent::KeyPress:
        // Seen at the window (the first receiver of a key from the window system) and again
        // at each widget it travels through: each sighting requests the (idempotent) E-STOP.
        if (static_cast<QKeyEvent *>(event)->key() == Qt::Key_Escape)
            emit eStopRequested();
        break;
    case QEvent::MouseButtonPress:
        if (watched->isWindowType() && m_eStopButton && m_eStopButton->isVisible() &&
            m_eStopButton->isEnabled() &&
            static_cast<QMouseEvent *>(event)->button() == Qt::LeftButton) {
            const QPoint global = static_cast<QMouseEvent *>(event)->globalPosition().toPoint();
            if (overEStop(global))
                emit eStopRequested();
        }
        break;
    case QEvent::Polish:
        if (watched->isWidgetType()) {
            auto *w = static_cast<QWidget *>(watched);
            if (isWheelEditable(w) && (w->focusPolicy() & Qt::WheelFocus) == Qt::WheelFocus)
                w->setFocusPolicy(Qt::StrongFocus);
        }
        break;
    case QEvent::Wheel:
        if (watched->isWidgetType()) {
            auto *w = static_cast<QWidget *>(watched);
            if (isWheelEditable(w) && !w->hasFocus()) {
                event->ignore(); // not handled here: QApplication passes it to the parent
                return true;
            }
        }
        break;
    default:
        break;
    }
    return false;
}

} // namespace riasmc::ui
