#include "ui/gui_main.h"

#include "app/cli_options.h"
#include "app/config_error.h"
#include "ui/app_icon.h"
#include "ui/dashboard.h"
#include "ui/main_window.h"
#include "ui/tuning_panel.h"

#include <QApplication>
#include <QDir>
#include <QElapsedTimer>
#include <QImage>
#include <QTabWidget>
#include <QTemporaryDir>
#include <QTextStream>
#include <QThread>
#include <cstdio>

namespace riasmc::ui {

namespace {

int usage(const QString &message)
{
    QTextStream(stderr) << "riasmc-tuner: " << message << "\n";
    return 2;
}

bool haveDisplay()
{
    return !qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM") ||
           !qEnvironmentVariableIsEmpty("DISPLAY") ||
           !qEnvironmentVariableIsEmpty("WAYLAND_DISPLAY");
}

void setNames()
{
    QApplication::setApplicationName(QStringLiteral("riasmc-tuner"));
    QApplication::setOrganizationName(QStringLiteral("riasmc"));
    QApplication::setApplicationDisplayName(QStringLiteral("RIASMC Tuner"));
    QApplication::setDesktopFileName(QStringLiteral("riasmc-tuner"));
}

struct GuiArgs
{
    QString preset;
    QString overlay;
    QString screenshot;
    QString tab;        ///< --tab NAME: the side tab shown in the screenshot
    int tuneBudget = 0; ///< --tune N: a search of N evaluations in the Tuning tab first
    double duration = 0.0;
    bool haveDuration = false;
    int width = 1440, height = 900;
    bool available = false;
};

bool parse(const QStringList &args, GuiArgs &a, QString *error)
{
    app::CommandOptions o(
        QStringLiteral("gui"),
        {"--preset", "--overlay", "--screenshot", "--duration", "--size", "--tab", "--tune"}, {},
        {"--gui", "--gui-available"});
    try {
        o.parse(args);
    } catch (const app::ConfigError &e) {
        *error = e.message;
        return false;
    }
    if (!o.positional().isEmpty()) {
        *error = QStringLiteral("unknown GUI option '%1' (see --help)").arg(o.positional().first());
        return false;
    }
    a.available = o.isSet(QStringLiteral("--gui-available"));
    a.preset = o.value(QStringLiteral("--preset"));
    a.overlay = o.value(QStringLiteral("--overlay"));
    a.screenshot = o.value(QStringLiteral("--screenshot"));
    a.tab = o.value(QStringLiteral("--tab"));
    if (o.isSet(QStringLiteral("--tune"))) {
        const QString v = o.value(QStringLiteral("--tune"));
        bool ok = false;
        a.tuneBudget = v.toInt(&ok);
        if (!ok || a.tuneBudget < 8 || a.tuneBudget > 100000) {
            *error = QStringLiteral("--tune %1 is invalid: valid is a budget 8 .. 100000").arg(v);
            return false;
        }
    }
    if (o.isSet(QStringLiteral("--duration"))) {
        const QString v = o.value(QStringLiteral("--duration"));
        bool ok = false;
        a.duration = v.toDouble(&ok);
        if (!ok || !(a.duration > 0) || a.duration > 1e6) {
            *error = QStringLiteral("--duration %1 is invalid: valid is a number of seconds, "
                                    "0 < S <= 1e6")
                         .arg(v);
            return false;
        }
        a.haveDuration = true;
    }
    if (o.isSet(QStringLiteral("--size"))) {
        const QString v = o.value(QStringLiteral("--size"));
        const QStringList wh = v.split(QLatin1Char('x'));
        bool ok1 = false, ok2 = false;
        if (wh.size() == 2) {
            a.width = wh[0].toInt(&ok1);
            a.height = wh[1].toInt(&ok2);
        }
        if (!ok1 || !ok2 || a.width < 640 || a.height < 400 || a.width > 8000 || a.height > 8000) {
            *error = QStringLiteral("--size %1 is invalid: valid is WxH with 640 <= W <= 8000, "
                                    "400 <= H <= 8000")
                         .arg(v);
            return false;
        }
    }
    if (!a.screenshot.isEmpty() && !a.haveDuration) {
        *error = QStringLiteral("--screenshot needs --duration S (seconds of simulated time)");
        return false;
    }
    if (a.screenshot.isEmpty() && (!a.tab.isEmpty() || a.tuneBudget > 0)) {
        *error = QStringLiteral("--tab and --tune are for --screenshot");
        return false;
    }
    if (a.screenshot.isEmpty() && a.haveDuration) {
        *error = QStringLiteral("--duration is for --screenshot (a run's length is "
                                "scenario.duration_s in the GUI)");
        return false;
    }
    return true;
}

int screenshot(const GuiArgs &a)
{
    QTemporaryDir runs;
    MainWindow w;
    if (qEnvironmentVariableIsEmpty("RIASMC_RUNS_DIR"))
        w.setRunsFolder(runs.path());
    QString error;
    const QString preset = a.preset.isEmpty() ? QStringLiteral("sma-setpoint-500g") : a.preset;
    if (!w.selectPreset(preset, &error))
        return usage(QStringLiteral("--preset %1: %2").arg(preset, error));
    if (!a.overlay.isEmpty() && !w.openOverlay(a.overlay, &error))
        return usage(QStringLiteral("--overlay: %1").arg(error));
    w.setDuration(a.duration);
    w.setPace(MainWindow::PaceChoice::Fast);
    w.dashboard()->setWindow(Dashboard::Window::All);
    w.resize(a.width, a.height);
    w.show();
    QApplication::processEvents();
    if (!w.startRun()) {
        QTextStream(stderr) << "riasmc-tuner: --screenshot: the run did not start: "
                            << w.lastMessage() << "\n";
        return 3;
    }
    QElapsedTimer clock;
    clock.start();
    while (w.state() == MainWindow::RunState::Running ||
           w.state() == MainWindow::RunState::Stopping) {
        QApplication::processEvents(QEventLoop::AllEvents, 20);
        QThread::msleep(5);
        if (clock.elapsed() > 300000) {
            w.stopRun();
            QTextStream(stderr) << "riasmc-tuner: --screenshot: the run took over 300 s; stopped\n";
        }
    }
    const bool faulted = w.state() == MainWindow::RunState::Fault;
    if (!a.tab.isEmpty()) {
        auto *tabs = w.findChild<QTabWidget *>(QStringLiteral("sideTabs"));
        int found = -1;
        for (int i = 0; tabs && i < tabs->count(); ++i)
            if (tabs->tabText(i)
                    .replace(QStringLiteral("&&"), QStringLiteral("\x01"))
                    .remove(QLatin1Char('&'))
                    .replace(QLatin1Char('\x01'), QLatin1Char('&'))
                    .compare(a.tab, Qt::CaseInsensitive) == 0)
                found = i;
        if (found < 0)
            return usage(QStringLiteral("--tab %1: no such tab").arg(a.tab));
        tabs->setCurrentIndex(found);
    }
    if (a.tuneBudget > 0) {
        // A search of the default scenarios; its pick is selected and its run overlaid.
        TuningPanel *panel = w.tuningPanel();
        panel->setBudget(a.tuneBudget);
        panel->setVariations(1);
        if (!panel->startSearch(&error))
            return usage(QStringLiteral("--tune: %1").arg(error));
        QElapsedTimer tuneClock;
        tuneClock.start();
        while ((panel->searching() || panel->overlaysLoaded() == 0) &&
               tuneClock.elapsed() < 600000) {
            QApplication::processEvents(QEventLoop::AllEvents, 20);
            QThread::msleep(5);
            if (!panel->searching() && panel->selectedRow() < 0)
                break; // nothing feasible: no overlay comes
        }
    }
    w.dashboard()->replot();
    // Let the last messages lay out (posted layout requests) before the window is grabbed.
    QElapsedTimer settle;
    settle.start();
    while (settle.elapsed() < 300) {
        QApplication::processEvents(QEventLoop::AllEvents, 20);
        QThread::msleep(5);
    }
    const QImage image = w.grab().toImage();
    if (image.isNull() || !image.save(a.screenshot, "PNG")) {
        QTextStream(stderr) << "riasmc-tuner: --screenshot " << a.screenshot
                            << ": cannot write the image\n";
        return 3;
    }
    QTextStream out(stdout);
    out << "screenshot: " << a.screenshot << " (" << image.width() << "x" << image.height() << ", "
        << w.samplesSeen() << " samples, " << a.duration << " s simulated)\n";
    if (faulted) {
        QTextStream(stderr) << "riasmc-tuner: the run ended by a fault: " << w.lastMessage()
                            << "\n";
        return 3;
    }
    return 0;
}

} // namespace

bool isGuiCommand(const QStringList &args)
{
    if (args.isEmpty())
        return true;
    const QString &first = args.first();
    return first == QLatin1String("--gui") || first == QLatin1String("--gui-available") ||
           first.startsWith(QLatin1String("--screenshot")) ||
           first.startsWith(QLatin1String("--preset")) ||
           first.startsWith(QLatin1String("--overlay"));
}

int guiMain(int argc, char **argv, const QStringList &args)
{
    GuiArgs a;
    QString error;
    if (!parse(args, a, &error))
        return usage(error);
    if (a.available) {
        if (!haveDisplay()) {
            QTextStream(stderr) << "riasmc-tuner: no display (DISPLAY, WAYLAND_DISPLAY or "
                                   "QT_QPA_PLATFORM) for the GUI\n";
            return 1;
        }
        QApplication app(argc, argv);
        QTextStream(stdout) << "GUI available (platform " << QApplication::platformName() << ")\n";
        return 0;
    }
    if (!a.screenshot.isEmpty() && !haveDisplay())
        qputenv("QT_QPA_PLATFORM", "offscreen");
    if (!haveDisplay())
        return usage(QStringLiteral("no display for the GUI (set DISPLAY, or "
                                    "QT_QPA_PLATFORM=offscreen, or give a command: see --help)"));
    QApplication app(argc, argv);
    setNames();
    QApplication::setWindowIcon(appIcon());
    if (!a.screenshot.isEmpty()) {
        // Settings of its own: a screenshot neither depends on nor changes the user's layout.
        QApplication::setApplicationName(QStringLiteral("riasmc-tuner-screenshot"));
        return screenshot(a);
    }
    MainWindow w;
    if (!a.preset.isEmpty() && !w.selectPreset(a.preset, &error))
        return usage(QStringLiteral("--preset %1: %2").arg(a.preset, error));
    if (!a.overlay.isEmpty() && !w.openOverlay(a.overlay, &error))
        return usage(QStringLiteral("--overlay: %1").arg(error));
    w.show();
    return QApplication::exec();
}

} // namespace riasmc::ui
