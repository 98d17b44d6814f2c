#include "ui/main_menus.h"

#include "ui/dashboard.h"
#include "ui/main_window.h"
#include "ui/nonmodal.h"

#include <QMenuBar>

namespace riasmc::ui {

void addMainMenus(MainWindow &w)
{
    MainWindow *m = &w;
    QMenu *file = w.menuBar()->addMenu(MainWindow::tr("&File"));
    file->addAction(MainWindow::tr("&Load preset…"), QKeySequence::Open, m,
                    &MainWindow::loadPresetDialog);
    file->addAction(MainWindow::tr("&Save preset…"), QKeySequence::Save, m,
                    &MainWindow::savePresetDialog);
    file->addSeparator();
    // Ctrl+Q on every platform (QKeySequence::Quit is empty on some); the window asks first
    // when a run on hardware, edits or tuning results are at stake (MainWindow::closeEvent).
    QAction *quit = file->addAction(MainWindow::tr("&Quit"), QKeySequence(Qt::CTRL | Qt::Key_Q), m,
                                    &QWidget::close);
    quit->setObjectName(QStringLiteral("actionQuit"));
    QMenu *run = w.menuBar()->addMenu(MainWindow::tr("&Run"));
    QAction *start = run->addAction(MainWindow::tr("&Start"), QKeySequence(Qt::Key_F5), m,
                                    [m] { m->startRun(); });
    QAction *stop = run->addAction(MainWindow::tr("S&top"), QKeySequence(Qt::SHIFT | Qt::Key_F5), m,
                                   &MainWindow::stopRun);
    // F5 and Shift+F5 from every window of the application: a non-modal question, note or
    // file dialog with the focus does not take Start and Stop away (Esc: ui/operator_guard.h).
    start->setObjectName(QStringLiteral("actionStart"));
    stop->setObjectName(QStringLiteral("actionStop"));
    for (QAction *a : {start, stop})
        a->setShortcutContext(Qt::ApplicationShortcut);
    run->addAction(MainWindow::tr("&Reset estimator…"), m, &MainWindow::requestEstimatorReset);
    run->addAction(MainWindow::tr("Reset &E-STOP"), m, &MainWindow::resetEStop);
    run->addAction(MainWindow::tr("&Connect device"), m, [m] { m->connectDevice(); });
    run->addAction(MainWindow::tr("&Disconnect device"), m, &MainWindow::disconnectDevice);
    Dashboard *d = w.dashboard();
    QMenu *view = w.menuBar()->addMenu(MainWindow::tr("&View"));
    view->addAction(MainWindow::tr("&Pause / resume plots"), QKeySequence(Qt::Key_F6), m,
                    [d] { d->setPaused(!d->paused()); });
    view->addAction(MainWindow::tr("Window 10 s"), QKeySequence(Qt::CTRL | Qt::Key_1), m,
                    [d] { d->setWindow(Dashboard::Window::Seconds10); });
    view->addAction(MainWindow::tr("Window 60 s"), QKeySequence(Qt::CTRL | Qt::Key_2), m,
                    [d] { d->setWindow(Dashboard::Window::Seconds60); });
    view->addAction(MainWindow::tr("Window: all"), QKeySequence(Qt::CTRL | Qt::Key_3), m,
                    [d] { d->setWindow(Dashboard::Window::All); });
    QMenu *help = w.menuBar()->addMenu(MainWindow::tr("&Help"));
    help->addAction(MainWindow::tr("&Shortcuts"), m, [m] {
        showNote(
            m, MainWindow::tr("Shortcuts"),
            MainWindow::tr(
                "Esc\tE-STOP (safe output, latched)\nF5\tStart (Resume after Reset E-STOP)\n"
                "Shift+F5\tStop\n"
                "Ctrl+Return\tApply parameters\nF6\tPause / resume plots\n"
                "Ctrl+1/2/3\tTime window 10 s / 60 s / all\nEnd\tFollow the live data again\n\n"
                "Live or paused: drag to zoom, wheel zooms time (Shift+wheel: value), "
                "right-drag or arrows pan, double-click fits; the run records on."));
    });
}

} // namespace riasmc::ui
