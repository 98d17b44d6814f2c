#pragma once
// The operator's guard: an application-wide event filter that keeps the E-STOP reachable and
// stray input off the values that drive the hardware.
//
// E-STOP. Every Esc key press the application receives, whatever window, menu, pop-up,
// dialog or widget has the keyboard (a menu bar in keyboard mode, a combo pop-up, a line
// edit, a spin box, a plot, a file dialog), requests an E-STOP: the filter sees the press
// before any widget can swallow it, and lets it go on (the menu or dialog still closes). A
// mouse press over the E-STOP button requests it too, even when a menu or pop-up holds the
// mouse (the press that closes the pop-up is not lost). Requests are idempotent for the
// receiver (an E-STOP that is already latched stays latched). No Esc QShortcut may be
// registered anywhere: a matching shortcut would take the press before the windows see it.
//
// Wheel. A spin box, combo box or slider (not a scroll bar) changes on the mouse wheel only
// while it has the keyboard focus; without the focus the wheel goes on to the form around it
// (which scrolls). Such widgets take the focus by click or Tab, never by the wheel.
//
// Threading: GUI thread only.

#include <QObject>
#include <QPointer>

class QAbstractButton;
class QWidget;

namespace riasmc::ui {

class OperatorGuard : public QObject
{
    Q_OBJECT
public:
    /// Installs itself on the application (removed on destruction).
    explicit OperatorGuard(QObject *parent = nullptr);
    ~OperatorGuard() override;

    /// The button whose mouse press requests an E-STOP from any window state.
    void setEStopButton(QAbstractButton *button);
    /// True for the widgets the wheel could edit (spin boxes, combo boxes, sliders).
    static bool isWheelEditable(const QWidget *w);

signals:
    void eStopRequested();

protected:
    bool eventFilter(QObject *watched, QEvent *event) override;

private:
    bool overEStop(const QPoint &global) const;
    QPointer<QAbstractButton> m_eStopButton;
};

} // namespace riasmc::ui
