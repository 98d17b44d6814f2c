#pragma once
// The GUI tests' set-up (tests/ui): the application's test identity (test_app.h), the
// main window on a preset, shown and active, and the operator's ways in: a click through the
// window system path, a field's tab shown and scrolled into view. The tests drive real
// widgets with real events; this only keeps the set-up in one place.
#include "tests/common/test_app.h"
#include "ui/main_window.h"

#include <QApplication>
#include <QChart>
#include <QComboBox>
#include <QCoreApplication>
#include <QLegend>
#include <QLegendMarker>
#include <QScrollArea>
#include <QTabWidget>
#include <QtTest>
#include <memory>

namespace riasmc::test {

/// The named child of w, or a fatal test error.
template <typename T> T *child(QWidget *w, const char *name)
{
    T *c = w->findChild<T *>(QLatin1String(name));
    if (!c)
        qFatal("no child %s", name);
    return c;
}

struct WindowSetup
{
    QString preset = QStringLiteral("sma-setpoint-500g");
    ui::MainWindow::PaceChoice pace = ui::MainWindow::PaceChoice::TenTimes;
    double durationS = 0.0; ///< > 0: the run's length set (600: never ends by itself here)
    QSize size{1280, 800};
    bool waitActive = true; ///< wait until the window is exposed and active
};

/// The main window on setup's preset, recording into runsFolder, shown.
inline std::unique_ptr<ui::MainWindow> makeMainWindow(const QString &runsFolder,
                                                      const WindowSetup &setup = WindowSetup())
{
    auto w = std::make_unique<ui::MainWindow>();
    w->setRunsFolder(runsFolder);
    QString error;
    if (!w->selectPreset(setup.preset, &error))
        qFatal("preset: %s", qPrintable(error));
    w->setPace(setup.pace);
    if (setup.durationS > 0.0)
        w->setDuration(setup.durationS);
    w->resize(setup.size);
    w->show();
    if (!setup.waitActive)
        return w;
    if (!QTest::qWaitForWindowExposed(w.get()))
        qFatal("window not exposed");
    w->activateWindow();
    if (!QTest::qWaitForWindowActive(w.get()))
        qWarning("main window not active");
    return w;
}

/// The visible top-level window of type T named name (a non-modal question), or null.
template <typename T> T *shownWindow(const char *name)
{
    for (QWidget *top : QApplication::topLevelWidgets())
        if (auto *t = qobject_cast<T *>(top); t && t->isVisible() && t->objectName() == name)
            return t;
    return nullptr;
}

/// A left click at widget's centre (or at pos in it), delivered to its top-level window
/// through the window system path (where a modal window or a pop-up would intercept it).
inline void clickAt(QWidget *widget, QPoint pos = QPoint(-1, -1))
{
    if (pos.x() < 0)
        pos = widget->rect().center();
    QWindow *target = widget->window()->windowHandle(); // with a pop-up open, Qt routes it there
    const QPoint global = widget->mapToGlobal(pos);
    QTest::mouseClick(target, Qt::LeftButton, {}, target->mapFromGlobal(global));
    QCoreApplication::processEvents();
}

/// Shows field's tab of the side panel and scrolls it into view.
inline void reveal(ui::MainWindow &w, QWidget *field)
{
    auto *tabs = w.findChild<QTabWidget *>(QStringLiteral("sideTabs"));
    for (int i = 0; i < tabs->count(); ++i)
        if (tabs->widget(i)->isAncestorOf(field))
            tabs->setCurrentIndex(i);
    QCoreApplication::processEvents(); // the tab laid out: its scroll area has its size
    for (QScrollArea *a : w.findChildren<QScrollArea *>())
        if (a->isAncestorOf(field))
            a->ensureWidgetVisible(field);
    QCoreApplication::processEvents();
}

/// Picks box's entry whose data is data, as a pick in its pop-up does (the index set, then
/// activated emitted); false when there is no such entry.
inline bool pickItem(QComboBox *box, const QVariant &data)
{
    const int i = box->findData(data);
    if (i < 0)
        return false;
    box->setCurrentIndex(i);
    emit box->activated(i);
    return true;
}

/// The entries a chart's legend shows, in order.
inline QStringList legendLabels(const QChart *chart)
{
    QCoreApplication::processEvents(); // the legend laid out
    QStringList labels;
    for (const QLegendMarker *m : chart->legend()->markers())
        if (m->isVisible())
            labels << m->label();
    return labels;
}

} // namespace riasmc::test
