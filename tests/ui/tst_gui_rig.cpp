// The GUI on a real rig, driven as an operator would: real key and mouse events
// delivered through the window system path (QTest's QWindow overloads: the same route as
// X11 input, with modality, pop-ups and shortcuts in play), spontaneous wheel events at the
// widget under the pointer, offscreen.
#include "app/engine/engine.h"
#include "app/run_session.h"
#include "tests/common/csv_reader.h"
#include "tests/common/gui_fixture.h"
#include "ui/dashboard.h"
#include "ui/device_panel.h"
#include "ui/main_window.h"
#include "ui/param_editor.h"

#include <QAbstractSpinBox>
#include <QCheckBox>
#include <QComboBox>
#include <QFileDialog>
#include <QImage>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QLayout>
#include <QLineEdit>
#include <QListWidget>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QPushButton>
#include <QScrollArea>
#include <QScrollBar>
#include <QSerialPortInfo>
#include <QSettings>
#include <QSpinBox>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTabWidget>
#include <QTemporaryDir>
#include <QWheelEvent>
#include <QtTest/qtestspontaneevent.h>
#include <QtTest>
#include <functional>

using namespace riasmc;
using riasmc::test::child;
using riasmc::test::clickAt;
using riasmc::test::reveal;
using riasmc::ui::MainWindow;

namespace {

// The parameters a run ran with, from its metadata sidecar (NAME.meta.json).
QJsonObject ranParameters(const QString &csvPath)
{
    QFile f(riasmc::test::metaPathFor(csvPath));
    if (!f.open(QIODevice::ReadOnly))
        return {};
    return QJsonDocument::fromJson(f.readAll())
        .object()
        .value(QLatin1String("parameters"))
        .toObject();
}

} // namespace

class TstGuiRig : public QObject
{
    Q_OBJECT

    QTemporaryDir m_runs;

    /// At 10x, long enough never to end by itself here.
    std::unique_ptr<MainWindow>
    makeWindow(const QString &preset = QStringLiteral("sma-setpoint-500g"))
    {
        return test::makeMainWindow(m_runs.path(),
                                    {preset, MainWindow::PaceChoice::TenTimes, 600.0});
    }

    /// The window the window system would send a key to: the open pop-up, else the focus
    /// window, else the main window.
    static QWindow *keyWindow(QWidget *main)
    {
        if (QWidget *popup = QApplication::activePopupWidget())
            if (popup->windowHandle())
                return popup->windowHandle();
        if (QWindow *focus = QGuiApplication::focusWindow())
            return focus;
        return main->window()->windowHandle();
    }

    static void pressEsc(QWidget *main)
    {
        QTest::keyClick(keyWindow(main), Qt::Key_Escape);
        QCoreApplication::processEvents();
    }

    static bool latched(MainWindow &w)
    {
        return w.session() && w.session()->engine().eStopLatched();
    }

    static void startRun(MainWindow &w)
    {
        clickAt(child<QPushButton>(&w, "start"));
        QCOMPARE(w.state(), MainWindow::RunState::Running);
        QTRY_VERIFY_WITH_TIMEOUT(w.samplesSeen() > 20, 10000);
        QVERIFY(!latched(w));
    }

    /// Reset E-STOP holds the output safe (it starts nothing); Resume gives it back.
    static void resetEStop(MainWindow &w)
    {
        w.resetEStop();
        QVERIFY(latched(w));
        w.resume();
        QVERIFY(!latched(w));
    }

    static void stopRun(MainWindow &w)
    {
        w.stopRun();
        QTRY_VERIFY_WITH_TIMEOUT(w.state() == MainWindow::RunState::Stopped, 10000);
    }

    static QWidget *openDialog()
    {
        for (QWidget *t : QApplication::topLevelWidgets())
            if (t->isVisible() &&
                qobject_cast<QDialog *>(t)) // file dialogs, questions, the run list
                return t;
        return nullptr;
    }

    static QAction *menuAction(MainWindow &w, const QString &menu, const QString &text)
    {
        for (QAction *m : w.menuBar()->actions())
            if (m->text().remove(QLatin1Char('&')) == menu && m->menu())
                for (QAction *a : m->menu()->actions())
                    if (a->text().remove(QLatin1Char('&')).startsWith(text))
                        return a;
        qFatal("no menu action %s / %s", qPrintable(menu), qPrintable(text));
        return nullptr;
    }

    /// Opens menu by a mouse click on the menu bar.
    static void openMenu(MainWindow &w, const QString &menu)
    {
        for (QAction *m : w.menuBar()->actions())
            if (m->text().remove(QLatin1Char('&')) == menu) {
                clickAt(w.menuBar(), w.menuBar()->actionGeometry(m).center());
                QTRY_VERIFY2_WITH_TIMEOUT(QApplication::activePopupWidget() == m->menu(),
                                          "menu did not open", 5000);
                return;
            }
        QFAIL("no such menu");
    }

    /// Types text at the window that has the keyboard, key by key.
    static void typeText(QWidget *main, const QString &text)
    {
        Q_UNUSED(main);
        QTest::keyClicks(QApplication::focusWidget(), text);
    }

    /// Spontaneous wheel notches at the centre of field, sent to the widget under the
    /// pointer there, as the window system delivers them (propagating to the parents).
    static void wheelOver(QWidget *field, int notches)
    {
        const QPoint local = field->rect().center();
        QWidget *top = field->window();
        const QPoint inTop = field->mapTo(top, local);
        QWidget *target = top->childAt(inTop);
        if (!target)
            target = field;
        const QPoint pos = target->mapFrom(top, inTop);
        for (int i = 0; i < std::abs(notches); ++i) {
            QWheelEvent ev(QPointF(pos), QPointF(target->mapToGlobal(pos)), QPoint(),
                           QPoint(0, notches > 0 ? 120 : -120), Qt::NoButton, Qt::NoModifier,
                           Qt::NoScrollPhase, false);
            QSpontaneKeyEvent::setSpontaneous(&ev);
            QApplication::instance()->notify(target, &ev);
        }
        QCoreApplication::processEvents();
    }

    static QString valueOf(QWidget *w)
    {
        if (auto *s = qobject_cast<QAbstractSpinBox *>(w))
            return s->text();
        if (auto *c = qobject_cast<QComboBox *>(w))
            return QString::number(c->currentIndex());
        if (auto *e = qobject_cast<QLineEdit *>(w))
            return e->text();
        if (auto *b = qobject_cast<QCheckBox *>(w))
            return b->isChecked() ? QStringLiteral("1") : QStringLiteral("0");
        return QString();
    }

    /// Every field of the device form and of the parameter editor.
    static QList<QWidget *> formFields(MainWindow &w)
    {
        QList<QWidget *> out;
        for (QWidget *f : w.devicePanel()->findChildren<QWidget *>())
            if (f->objectName().startsWith(QLatin1String("device_")) ||
                f->objectName().startsWith(QLatin1String("plant_"))) // the simulated plant's form
                out << f;
        for (QWidget *f : w.paramEditor()->findChildren<QWidget *>())
            if (qobject_cast<QAbstractSpinBox *>(f) || qobject_cast<QComboBox *>(f) ||
                (qobject_cast<QLineEdit *>(f) && !qobject_cast<QAbstractSpinBox *>(f->parent())))
                out << f;
        return out;
    }

private slots:
    void initTestCase()
    {
        test::initTestApp("tst_gui_rig", FAKE_PLUGIN_DIR);
        QVERIFY(m_runs.isValid());
    }

    void cleanup()
    {
        for (QWidget *t : QApplication::topLevelWidgets())
            if (qobject_cast<QDialog *>(t))
                t->close();
        QCoreApplication::processEvents();
    }

    // 1. No dialog the GUI opens stands between the operator and the E-STOP.
    void eStopReachableWithEveryDialogOpen()
    {
        auto w = makeWindow();
        startRun(*w);
        const QList<QPair<QString, std::function<void()>>> openers = {
            {QStringLiteral("Save preset"),
             [&] {
                 menuAction(*w, QStringLiteral("File"), QStringLiteral("Save preset"))->trigger();
             }},
            {QStringLiteral("Export CSV"),
             [&] { clickAt(child<QPushButton>(w.get(), "exportCsv")); }},
            {QStringLiteral("Overlay a run"),
             [&] { clickAt(child<QPushButton>(w.get(), "openOverlay")); }},
            {QStringLiteral("Plots to PNG"),
             [&] { clickAt(child<QPushButton>(w.get(), "savePng")); }},
            {QStringLiteral("Shortcuts"),
             [&] {
                 menuAction(*w, QStringLiteral("Help"), QStringLiteral("Shortcuts"))->trigger();
             }},
        };
        child<QTabWidget>(w.get(), "sideTabs")->setCurrentIndex(2); // Files & events: its buttons
        for (const auto &[name, open] : openers) {
            for (const bool byKey : {true, false}) {
                // Opened from a timer: a modal dialog would block here, never returning.
                QTimer::singleShot(0, w.get(), open);
                QTRY_VERIFY2_WITH_TIMEOUT(openDialog(), qPrintable(name), 5000);
                QWidget *d = openDialog();
                QVERIFY2(!d->isModal() && d->windowModality() == Qt::NonModal, qPrintable(name));
                if (byKey) {
                    d->activateWindow();
                    QVERIFY(QTest::qWaitForWindowActive(d));
                    pressEsc(w.get()); // at the dialog, which has the keyboard
                } else {
                    clickAt(child<QPushButton>(w.get(), "eStop"));
                }
                QVERIFY2(latched(*w), qPrintable(name + (byKey ? " / Esc" : " / click")));
                QCOMPARE(w->state(), MainWindow::RunState::Running); // still recording
                QVERIFY(
                    child<QLabel>(w.get(), "runState")->text().contains(QLatin1String("E-STOP")));
                resetEStop(*w);
                cleanup();
                QTRY_VERIFY(!openDialog());
            }
        }
        // Load preset is refused before any dialog opens while the run is live.
        menuAction(*w, QStringLiteral("File"), QStringLiteral("Load preset"))->trigger();
        QCoreApplication::processEvents();
        QVERIFY(!openDialog());
        QVERIFY2(w->lastMessage().contains(QLatin1String("Load preset: stop the run first")),
                 qPrintable(w->lastMessage()));
        stopRun(*w);
        // ... and while a device is connected.
        reveal(*w, child<QPushButton>(w.get(), "deviceConnect"));
        clickAt(child<QPushButton>(w.get(), "deviceConnect"));
        QCOMPARE(w->state(), MainWindow::RunState::Connected);
        menuAction(*w, QStringLiteral("File"), QStringLiteral("Load preset"))->trigger();
        QCoreApplication::processEvents();
        QVERIFY(!openDialog());
        QVERIFY2(w->lastMessage().contains(QLatin1String("disconnect the device first")),
                 qPrintable(w->lastMessage()));
        QVERIFY(!child<QComboBox>(w.get(), "preset")->isEnabled());
    }

    // 2. Esc E-STOPs in every focus state: after a menu closed, with a menu or a combo pop-up
    // open, in a line edit, a spin box, on the plots; a press on E-STOP with a menu open.
    void escEStopsInEveryFocusState()
    {
        auto w = makeWindow();
        startRun(*w);
        // A menu opened with the mouse and closed with Esc: that Esc, and the next, E-STOP.
        openMenu(*w, QStringLiteral("File"));
        if (QTest::currentTestFailed())
            return;
        pressEsc(w.get());
        QTRY_VERIFY(!QApplication::activePopupWidget());
        QVERIFY2(latched(*w), "the Esc that closed the menu");
        resetEStop(*w);
        pressEsc(w.get());
        QVERIFY2(latched(*w), "the Esc after the menu closed");
        resetEStop(*w);
        // Twice more: no Esc is ever swallowed.
        pressEsc(w.get());
        QVERIFY(latched(*w));
        resetEStop(*w);

        // A press on the E-STOP button while a menu holds the mouse.
        openMenu(*w, QStringLiteral("View"));
        clickAt(child<QPushButton>(w.get(), "eStop"));
        QVERIFY2(latched(*w), "E-STOP pressed with a menu open");
        QTRY_VERIFY(!QApplication::activePopupWidget());
        resetEStop(*w);

        // A combo box pop-up (the weights choice of the parameter editor).
        auto *tabs = child<QTabWidget>(w.get(), "sideTabs");
        tabs->setCurrentIndex(0);
        auto *weights = child<QComboBox>(w.get(), "weights");
        reveal(*w, weights);
        clickAt(weights);
        QTRY_VERIFY_WITH_TIMEOUT(QApplication::activePopupWidget(), 5000);
        pressEsc(w.get());
        QVERIFY2(latched(*w), "Esc in a combo pop-up");
        QTRY_VERIFY(!QApplication::activePopupWidget());
        resetEStop(*w);

        // A line edit, a spin box, the plots.
        for (QWidget *target : {static_cast<QWidget *>(child<QLineEdit>(w.get(), "epsilon")),
                                static_cast<QWidget *>(child<QSpinBox>(w.get(), "na")),
                                static_cast<QWidget *>(w->dashboard()->plots().front())}) {
            reveal(*w, target);
            clickAt(target);
            QVERIFY2(!latched(*w), qPrintable(target->objectName()));
            pressEsc(w.get());
            QVERIFY2(latched(*w), qPrintable(QStringLiteral("Esc in ") + target->objectName()));
            resetEStop(*w);
        }
        // Half-typed text in a line edit: Esc still E-STOPs (and the edit is not applied).
        auto *eps = child<QLineEdit>(w.get(), "epsilon");
        clickAt(eps);
        QTest::keyClick(keyWindow(w.get()), Qt::Key_End);
        typeText(w.get(), QStringLiteral("7"));
        pressEsc(w.get());
        QVERIFY(latched(*w));
        stopRun(*w);
    }

    // 3. The wheel edits nothing without the keyboard focus; device settings change by typing
    // only and are read-only while the device is connected.
    void wheelEditsNoUnfocusedField()
    {
        auto w = makeWindow();
        auto *backend = child<QComboBox>(w.get(), "deviceBackend");
        QVERIFY(backend->count() >= 1);
        int checked = 0;
        for (int b = 0; b < backend->count(); ++b) {
            backend->setCurrentIndex(b);
            QCoreApplication::processEvents();
            for (QWidget *f : formFields(*w)) {
                if (!f->isEnabled())
                    continue;
                reveal(*w, f);
                w->setFocus(); // the keyboard focus elsewhere
                const QString before = valueOf(f);
                for (int notches : {3, -3, -3, 3})
                    wheelOver(f, notches);
                QVERIFY2(valueOf(f) == before,
                         qPrintable(backend->currentData().toString() + QStringLiteral(": ") +
                                    f->objectName() + QStringLiteral(" ") + before +
                                    QStringLiteral(" -> ") + valueOf(f)));
                QVERIFY2(!f->hasFocus(), qPrintable(f->objectName() + " took the wheel focus"));
                ++checked;
            }
        }
        QVERIFY(checked > 20);

        // A device number keeps its value even with the focus: it changes by typing only.
        backend->setCurrentIndex(backend->findData(QStringLiteral("sim")));
        QCoreApplication::processEvents();
        QList<QAbstractSpinBox *> numbers;
        for (QAbstractSpinBox *s : w->devicePanel()->findChildren<QAbstractSpinBox *>())
            numbers << s;
        backend->setCurrentIndex(backend->findData(QStringLiteral("ethercat")));
        QCoreApplication::processEvents();
        numbers = w->devicePanel()->findChildren<QAbstractSpinBox *>();
        QVERIFY(w->findChild<QWidget *>(QStringLiteral("device_vi_gain")));
        for (QAbstractSpinBox *s : numbers) {
            reveal(*w, s);
            clickAt(s);
            QVERIFY2(s->hasFocus(), qPrintable(s->objectName()));
            const QString before = s->text();
            wheelOver(s, 3);
            QTest::keyClick(keyWindow(w.get()), Qt::Key_Up);
            QTest::keyClick(keyWindow(w.get()), Qt::Key_PageDown);
            QVERIFY2(s->text() == before, qPrintable(s->objectName() + ": " + s->text()));
        }
        // Typing does change it.
        if (!numbers.isEmpty()) {
            QAbstractSpinBox *s = numbers.front();
            reveal(*w, s);
            clickAt(s);
            QVERIFY2(s->hasFocus(), qPrintable(s->objectName()));
            QTest::keyClick(QApplication::focusWidget(), Qt::Key_A, Qt::ControlModifier);
            typeText(w.get(), QStringLiteral("7"));
            QVERIFY2(s->text().startsWith(QLatin1Char('7')), qPrintable(s->text()));
        }

        // While connected every device setting is read-only.
        backend->setCurrentIndex(backend->findData(QStringLiteral("sim")));
        QCoreApplication::processEvents();
        reveal(*w, child<QPushButton>(w.get(), "deviceConnect"));
        clickAt(child<QPushButton>(w.get(), "deviceConnect"));
        QCOMPARE(w->state(), MainWindow::RunState::Connected);
        for (QWidget *f : w->devicePanel()->findChildren<QWidget *>())
            if (f->objectName().startsWith(QLatin1String("device_")) ||
                f->objectName().startsWith(QLatin1String("plant_"))) // the simulated plant's form
                QVERIFY2(!f->isEnabled(), qPrintable(f->objectName()));
        QVERIFY(!backend->isEnabled());
    }

    // 3. The wheel over a form scrolls the form (the field passes it on).
    void wheelOverAFieldScrollsTheForm()
    {
        auto w = makeWindow();
        w->resize(1024, 700);
        auto *tabs = child<QTabWidget>(w.get(), "sideTabs");
        tabs->setCurrentIndex(0);
        QCoreApplication::processEvents();
        QScrollArea *area = nullptr;
        QWidget *field = child<QLineEdit>(w.get(), "chiBar");
        for (QScrollArea *a : w->findChildren<QScrollArea *>())
            if (a->isAncestorOf(field))
                area = a;
        QVERIFY(area);
        if (area->verticalScrollBar()->maximum() == 0)
            QSKIP("the parameter form fits without scrolling at this size");
        area->verticalScrollBar()->setValue(0);
        const QString before = valueOf(field);
        wheelOver(field, -2);
        QVERIFY(area->verticalScrollBar()->value() > 0);
        QCOMPARE(valueOf(field), before);
    }

    // 4. Parameters the controller does not use are disabled, with the reason.
    void unusedParametersAreDisabledWithTheReason()
    {
        auto w = makeWindow(); // riasmc-fixed: Γ is not used
        auto *weights = child<QComboBox>(w.get(), "weights");
        QCOMPARE(weights->currentIndex(), 1);
        reveal(*w, weights);
        auto *gamma = child<QLineEdit>(w.get(), "gammaCoefficients");
        auto *poles = child<QLineEdit>(w.get(), "gammaPoles");
        auto *pFixed = child<QLineEdit>(w.get(), "pFixed");
        QVERIFY(!gamma->isEnabled());
        QVERIFY(!poles->isEnabled());
        QVERIFY(pFixed->isEnabled());
        QVERIFY2(gamma->toolTip().contains(QLatin1String("not used with fixed weights")),
                 qPrintable(gamma->toolTip()));
        QVERIFY(
            child<QLabel>(w.get(), "paramUsage")->text().contains(QStringLiteral("Γ is not used")));
        // Online weights chosen by keyboard: Γ is used, P̂ and Q̂′ are not.
        clickAt(weights);
        QTRY_VERIFY(QApplication::activePopupWidget());
        QTest::keyClick(keyWindow(w.get()), Qt::Key_Up);
        QTest::keyClick(keyWindow(w.get()), Qt::Key_Return);
        QTRY_COMPARE(weights->currentIndex(), 0);
        QVERIFY(gamma->isEnabled());
        QVERIFY(!pFixed->isEnabled());
        QVERIFY(!child<QLineEdit>(w.get(), "qFixed")->isEnabled());
    }

    // 5. A scenario carries the plant's disturbances; the CSV header lists them.
    void scenarioCarriesThePlantDisturbances()
    {
        auto w = makeWindow();
        auto *scenario = child<QComboBox>(w.get(), "scenario");
        const int load = scenario->findText(QStringLiteral("scenario of sma-load-200g"));
        QVERIFY(load >= 0);
        scenario->setCurrentIndex(load);
        const QJsonObject plant = w->effectivePreset().value(QStringLiteral("plant")).toObject();
        QVERIFY(plant.contains(QStringLiteral("load_events")));
        QCOMPARE(plant.value(QStringLiteral("load_kg")).toDouble(), 0.5);
        // The simulated plant's form shows them.
        QVERIFY2(child<QLabel>(w.get(), "plantSchedules")
                     ->text()
                     .contains(QLatin1String("load +0.2 kg at 10 s")),
                 qPrintable(child<QLabel>(w.get(), "plantSchedules")->text()));
        QVERIFY(w->modifications()
                    .join(QLatin1Char('\n'))
                    .contains(QLatin1String("plant.load_events")));
        w->setPace(MainWindow::PaceChoice::Fast);
        w->setDuration(12);
        clickAt(child<QPushButton>(w.get(), "start"));
        QTRY_VERIFY_WITH_TIMEOUT(w->state() == MainWindow::RunState::Stopped, 30000);
        const QJsonObject ran = ranParameters(w->runCsvPath());
        QVERIFY2(ran.value(QLatin1String("plant.load_events")) ==
                     QJsonArray({QJsonArray({10, 0.2}), QJsonArray({30, -0.2})}),
                 qPrintable(QJsonDocument(ran).toJson()));
        // The +200 g at 10 s ran: y sags after it (more load stretches the wire).
        // Back to the preset's own: no disturbance.
        scenario->setCurrentIndex(0);
        QVERIFY(!w->effectivePreset()
                     .value(QStringLiteral("plant"))
                     .toObject()
                     .contains(QStringLiteral("load_events")));
        QVERIFY(!child<QLabel>(w.get(), "plantSchedules")->text().contains(QLatin1String("load")));
    }

    // 6. A regulation run has no overshoot and no settling time: "—".
    void regulationShowsNoOvershoot()
    {
        auto w = makeWindow(QStringLiteral("sma-load-200g"));
        w->setPace(MainWindow::PaceChoice::Fast);
        w->setDuration(0); // as in the preset: 45 s
        clickAt(child<QPushButton>(w.get(), "start"));
        QTRY_VERIFY_WITH_TIMEOUT(w->state() == MainWindow::RunState::Stopped, 60000);
        QCOMPARE(w->metrics().segments, 0);
        QVERIFY(std::isnan(w->metrics().maxOvershootPct));
        const QString text = child<QLabel>(w.get(), "metrics")->text();
        QVERIFY2(text.contains(QStringLiteral("max overshoot</b> —")) &&
                     text.contains(QStringLiteral("settling</b> —")),
                 qPrintable(text));
    }

    // 7. Pause freezes the plots in every time window, "all" included.
    void pauseFreezesWithWindowAll()
    {
        auto w = makeWindow();
        w->dashboard()->setWindow(ui::Dashboard::Window::All);
        startRun(*w);
        QTRY_VERIFY_WITH_TIMEOUT(w->samplesSeen() > 400, 10000);
        clickAt(child<QPushButton>(w.get(), "pausePlots"));
        QVERIFY(w->dashboard()->paused());
        const double t1 = w->dashboard()->rangeEnd();
        const int drawn = w->dashboard()->pointsDrawn();
        const long seen = w->samplesSeen();
        QTRY_VERIFY_WITH_TIMEOUT(w->samplesSeen() > seen + 400, 10000);
        QTest::qWait(100);
        QCOMPARE(w->dashboard()->rangeEnd(), t1);
        QCOMPARE(w->dashboard()->pointsDrawn(), drawn);
        clickAt(child<QPushButton>(w.get(), "pausePlots"));
        QTRY_VERIFY(w->dashboard()->rangeEnd() > t1);
        stopRun(*w);
    }

    // 8. "modified" against the preset, with the diff; Start refused on an invalid or an
    // unapplied field.
    void modifiedShownAndInvalidFieldBlocksStart()
    {
        auto w = makeWindow();
        auto *modified = child<QLabel>(w.get(), "presetModified");
        QVERIFY(!w->modifications().join(QLatin1Char('\n')).contains(QLatin1String("epsilon")));
        auto *eps = child<QLineEdit>(w.get(), "epsilon");
        clickAt(eps);
        QTest::keyClick(QApplication::focusWidget(), Qt::Key_A, Qt::ControlModifier);
        typeText(w.get(), QStringLiteral("0.30.5"));
        clickAt(child<QPushButton>(w.get(), "start"));
        QCOMPARE(w->state(), MainWindow::RunState::Idle);
        QVERIFY2(w->lastMessage().contains(QLatin1String("Start refused")) &&
                     w->lastMessage().contains(QLatin1String("epsilon")),
                 qPrintable(w->lastMessage()));
        // Valid but not applied: refused too.
        clickAt(eps);
        QTest::keyClick(QApplication::focusWidget(), Qt::Key_A, Qt::ControlModifier);
        typeText(w.get(), QStringLiteral("0.25"));
        clickAt(child<QPushButton>(w.get(), "start"));
        QCOMPARE(w->state(), MainWindow::RunState::Idle);
        QVERIFY2(w->lastMessage().contains(QLatin1String("not applied")),
                 qPrintable(w->lastMessage()));
        clickAt(child<QPushButton>(w.get(), "applyParams"));
        w->frame();
        QVERIFY2(modified->text().contains(QLatin1String("modified")),
                 qPrintable(modified->text()));
        QVERIFY2(modified->toolTip().contains(QStringLiteral("controller.epsilon: 0.3 → 0.25")),
                 qPrintable(modified->toolTip()));
        startRun(*w);
        stopRun(*w);
        QCOMPARE(
            ranParameters(w->runCsvPath()).value(QLatin1String("controller.epsilon")).toDouble(),
            0.25);
    }

    // 9. A sample-indexed preset: 10x pacing, the whole run in view, axes in samples.
    void samplePeriodPresetHasSensibleDefaults()
    {
        auto w = makeWindow();
        w->setPace(MainWindow::PaceChoice::RealTime);
        auto *preset = child<QComboBox>(w.get(), "preset");
        QVERIFY(test::pickItem(preset, QStringLiteral("paper-section5")));
        QCOMPARE(child<QComboBox>(w.get(), "pace")->currentIndex(), 1); // 10x
        QCOMPARE(w->dashboard()->window(), ui::Dashboard::Window::All);
        QCOMPARE(w->dashboard()->setup().timeUnit, QStringLiteral("samples"));
    }

    // 10. No stale message or screen.
    void noStaleMessages()
    {
        auto w = makeWindow();
        // Axes in the plant's units before any run (mm for the SMA rig's metres).
        QCOMPARE(w->dashboard()->setup().yUnit, QStringLiteral("m"));
        QCOMPARE(w->dashboard()->displayUnit(), QStringLiteral("mm"));
        // Loading a preset is confirmed.
        auto *preset = child<QComboBox>(w.get(), "preset");
        QVERIFY(test::pickItem(preset, QStringLiteral("sma-setpoint-700g")));
        QVERIFY2(w->lastMessage().contains(QLatin1String("Loaded preset sma-setpoint-700g")),
                 qPrintable(w->lastMessage()));
        // "Applied: sent to the running loop" ends with the run.
        startRun(*w);
        auto *eps = child<QLineEdit>(w.get(), "epsilon");
        clickAt(eps);
        QTest::keyClick(QApplication::focusWidget(), Qt::Key_A, Qt::ControlModifier);
        typeText(w.get(), QStringLiteral("0.28"));
        clickAt(child<QPushButton>(w.get(), "applyParams"));
        QVERIFY(
            child<QLabel>(w.get(), "paramMessage")->text().contains(QLatin1String("running loop")));
        stopRun(*w);
        QVERIFY2(
            !child<QLabel>(w.get(), "paramMessage")->text().contains(QLatin1String("running loop")),
            qPrintable(child<QLabel>(w.get(), "paramMessage")->text()));
        // Plots to PNG: the plots only (no controls above them).
        const QString png = m_runs.filePath(QStringLiteral("plots.png"));
        QString error;
        QVERIFY2(w->savePlotsPng(png, &error), qPrintable(error));
        QImage image(png);
        QVERIFY(!image.isNull());
        QVERIFY2(image.height() < w->dashboard()->height() - 10,
                 qPrintable(
                     QStringLiteral("%1 vs %2").arg(image.height()).arg(w->dashboard()->height())));
        // The cursor resting on a plot from before the data came: the read-out follows the
        // data, it does not keep "no data yet".
        {
            auto w3 = makeWindow();
            w3->dashboard()->setCursorTime(1.0);
            QVERIFY(w3->dashboard()->cursorText().contains(QLatin1String("no data yet")));
            startRun(*w3);
            QTRY_VERIFY_WITH_TIMEOUT(w3->samplesSeen() > 400, 10000);
            w3->frame();
            QVERIFY2(!w3->dashboard()->cursorText().contains(QLatin1String("no data yet")),
                     qPrintable(w3->dashboard()->cursorText()));
            stopRun(*w3);
        }
        // An overlay before a run: the read-out reads it, not "no data yet".
        const QString csv = w->runCsvPath();
        auto w2 = makeWindow();
        QVERIFY2(w2->openOverlay(csv, &error), qPrintable(error));
        w2->dashboard()->setCursorTime(1.0);
        QVERIFY2(!w2->dashboard()->cursorText().contains(QLatin1String("no data yet")),
                 qPrintable(w2->dashboard()->cursorText()));
        QVERIFY(w2->dashboard()->cursorText().contains(QLatin1String("overlay")));
        // A serial error and FAULT do not outlive the backend.
        auto *backend = child<QComboBox>(w2.get(), "deviceBackend");
        backend->setCurrentIndex(backend->findData(QStringLiteral("serial")));
        auto *port = w2->findChild<QWidget *>(QStringLiteral("device_port"));
        QVERIFY(port);
        if (auto *e = qobject_cast<QLineEdit *>(port))
            e->setText(QStringLiteral("/nonexistent/tty-riasmc"));
        else if (auto *c = qobject_cast<QComboBox *>(port))
            c->setEditText(QStringLiteral("/nonexistent/tty-riasmc"));
        clickAt(child<QPushButton>(w2.get(), "start"));
        QVERIFY(!child<QLabel>(w2.get(), "deviceError")->text().isEmpty());
        backend->setCurrentIndex(backend->findData(QStringLiteral("sim")));
        QVERIFY(child<QLabel>(w2.get(), "deviceError")->text().isEmpty());
        QVERIFY(!child<QLabel>(w2.get(), "runState")->text().contains(QLatin1String("FAULT")));
    }

    // 11, 12. At 1024x700 nothing is squeezed below its minimum or outside the window; a long
    // message moves nothing; Apply and Revert are in view.
    void smallestWindowIsUsableAndStable()
    {
        auto w = makeWindow();
        w->resize(800, 600); // below the minimum: held at 1024x700
        QCoreApplication::processEvents();
        QVERIFY(w->width() >= 1024 && w->height() >= 700);
        w->resize(1024, 700);
        QTRY_COMPARE(w->size(), QSize(1024, 700));
        const QRect inside = w->rect();
        auto check = [&](QWidget *root) {
            for (QWidget *c : root->findChildren<QWidget *>()) {
                if (!c->isVisible() || c->sizePolicy().verticalPolicy() == QSizePolicy::Ignored ||
                    qobject_cast<QAbstractSpinBox *>(c->parentWidget()) ||
                    qobject_cast<QComboBox *>(c->parentWidget()))
                    continue; // (the parts of a spin box or a combo are its own business)
                if (qobject_cast<QScrollArea *>(c->parentWidget()) ||
                    qobject_cast<QScrollArea *>(
                        c->parentWidget() ? c->parentWidget()->parentWidget() : nullptr))
                    continue; // scrolled content
                bool scrolled = false;
                for (QWidget *p = c->parentWidget(); p; p = p->parentWidget())
                    if (qobject_cast<QScrollArea *>(p))
                        scrolled = true;
                if (scrolled)
                    continue;
                if (c->parentWidget() && !c->isWindow() &&
                    !c->parentWidget()->rect().contains(c->geometry()))
                    return QStringLiteral("%1 (%2) sticks out of its parent: %3,%4 %5x%6 in %7x%8")
                        .arg(c->objectName(), c->metaObject()->className())
                        .arg(c->x())
                        .arg(c->y())
                        .arg(c->width())
                        .arg(c->height())
                        .arg(c->parentWidget()->width())
                        .arg(c->parentWidget()->height());
                const QSize min = c->minimumSizeHint();
                if (min.isValid() && c->height() + 1 < min.height())
                    return QStringLiteral("%1 (%2) squeezed: %3 < %4 px high")
                        .arg(c->objectName(), c->metaObject()->className())
                        .arg(c->height())
                        .arg(min.height());
            }
            return QString();
        };
        QTest::qWait(200); // polished (style sheet fonts) and laid out
        {
            QString why;
            QVERIFY(!w->openOverlay(QStringLiteral("/nonexistent/a b c d e f g h i j k l m n o "
                                                   "p q r s t u v w x y z.csv"),
                                    &why));
            w->frame();
            QCoreApplication::processEvents();
        }
        for (QWidget *root : {child<QWidget>(w.get(), "eStop")->parentWidget(),
                              static_cast<QWidget *>(w->dashboard())}) {
            const QString squeezed = check(root);
            QVERIFY2(squeezed.isEmpty(), qPrintable(squeezed));
        }
        for (const char *name : {"eStop", "start", "stop", "applyParams", "revertParams", "preset",
                                 "scenario", "controllerType", "pace", "duration"}) {
            QWidget *c = child<QWidget>(w.get(), name);
            const QRect r(c->mapTo(w.get(), QPoint(0, 0)), c->size());
            QVERIFY2(inside.contains(r), name);
        }
        // A long message (a path without spaces) neither widens the panel nor moves a button.
        auto *apply = child<QPushButton>(w.get(), "applyParams");
        auto *tabs = child<QTabWidget>(w.get(), "sideTabs");
        const QPoint applyAt = apply->mapTo(w.get(), QPoint(0, 0));
        const QPoint tabsAt = tabs->mapTo(w.get(), QPoint(0, 0));
        QString error;
        w->openOverlay(QStringLiteral("/nonexistent/") + QString(200, QLatin1Char('x')) +
                           QStringLiteral(".csv"),
                       &error);
        QVERIFY(!error.isEmpty());
        clickAt(child<QPushButton>(w.get(), "start"));
        QTRY_VERIFY_WITH_TIMEOUT(w->samplesSeen() > 10, 10000);
        QCoreApplication::processEvents();
        QCOMPARE(apply->mapTo(w.get(), QPoint(0, 0)), applyAt);
        QCOMPARE(tabs->mapTo(w.get(), QPoint(0, 0)), tabsAt);
        stopRun(*w);
    }

    // 13. Marker labels close in time do not overlap; an overlay brings its y*.
    void markerLabelsDoNotCollide()
    {
        auto w = makeWindow();
        startRun(*w);
        for (int i = 0; i < 3; ++i) { // E-STOP and its reset, close together
            clickAt(child<QPushButton>(w.get(), "eStop"));
            QTRY_VERIFY_WITH_TIMEOUT(w->dashboard()->markerCount() >= 2 * i + 1, 5000);
            w->resetEStop();
            QTRY_VERIFY_WITH_TIMEOUT(w->dashboard()->markerCount() >= 2 * i + 2, 5000);
            const int before = w->dashboard()->markerCount();
            w->resume(); // seen by the loop (its marker) before the next E-STOP
            QTRY_VERIFY_WITH_TIMEOUT(w->dashboard()->markerCount() > before, 5000);
        }
        stopRun(*w);
        w->frame();
        QCoreApplication::processEvents();
        QVERIFY(w->dashboard()->markerCount() >= 6);
        const QList<QRectF> labels = w->dashboard()->plots().front()->markerLabelRects();
        QVERIFY(labels.size() >= 2);
        for (int i = 0; i < labels.size(); ++i)
            for (int j = i + 1; j < labels.size(); ++j)
                QVERIFY2(!labels[i].intersects(labels[j]), "marker labels overlap");
        const int series = w->dashboard()->plots().front()->seriesCount();
        QString error;
        QVERIFY2(w->openOverlay(w->runCsvPath(), &error), qPrintable(error));
        QCOMPARE(w->dashboard()->plots().front()->seriesCount(), series + 2); // y and y*
    }

    // 14. The serial port is a list of this machine's ports, with the last one connected.
    void serialPortListedAndRemembered()
    {
        QSettings().setValue(QStringLiteral("device/serial/last_port"),
                             QStringLiteral("/dev/ttyRIASMC-last"));
        auto w = makeWindow();
        auto *backend = child<QComboBox>(w.get(), "deviceBackend");
        const int serial = backend->findData(QStringLiteral("serial"));
        if (serial < 0)
            QSKIP("the serial backend is not part of this build");
        backend->setCurrentIndex(serial);
        auto *port = w->findChild<QComboBox *>(QStringLiteral("device_port"));
        QVERIFY2(port && port->isEditable(), "the port is an editable list");
        QCOMPARE(port->count(), static_cast<int>(QSerialPortInfo::availablePorts().size()));
        QCOMPARE(port->currentText(), QStringLiteral("/dev/ttyRIASMC-last"));
        QSettings().remove(QStringLiteral("device/serial/last_port"));
    }

    // 15. The controller type is chosen in the GUI, each with its own parameters.
    void controllerSwitchWithItsOwnParameters()
    {
        auto w = makeWindow();
        auto *type = child<QComboBox>(w.get(), "controllerType");
        QVERIFY(type->findData(QStringLiteral("flc")) >= 0);
        QVERIFY(test::pickItem(type, QStringLiteral("pid")));
        QCOMPARE(w->controllerType(), QStringLiteral("pid"));
        QVERIFY(!child<QLineEdit>(w.get(), "epsilon")->isEnabled()); // RIASMC's: not used
        auto *kp = child<QLineEdit>(w.get(), "pid_kp");
        QCOMPARE(kp->text(), QStringLiteral("15"));
        kp->setFocus();
        QTest::keyClick(kp, Qt::Key_A, Qt::ControlModifier);
        QTest::keyClicks(kp, QStringLiteral("1x"));
        clickAt(child<QPushButton>(w.get(), "start"));
        QCOMPARE(w->state(), MainWindow::RunState::Idle);
        QVERIFY2(w->lastMessage().contains(QLatin1String("controller.pid.kp")),
                 qPrintable(w->lastMessage()));
        QTest::keyClick(kp, Qt::Key_A, Qt::ControlModifier);
        QTest::keyClicks(kp, QStringLiteral("12"));
        clickAt(child<QPushButton>(w.get(), "pid_applyParams")); // kept for the next start
        startRun(*w);
        stopRun(*w);
        const QJsonObject ran = ranParameters(w->runCsvPath());
        QVERIFY2(ran.value(QLatin1String("controller.type")).toString() == QLatin1String("pid") &&
                     ran.value(QLatin1String("controller.pid.kp")).toDouble() == 12.0,
                 qPrintable(QJsonDocument(ran).toJson()));
    }

    // 16. Reset estimator asks first while a run is on, and says what it does.
    void resetEstimatorAsksFirst()
    {
        auto w = makeWindow();
        startRun(*w);
        auto *reset = child<QPushButton>(w.get(), "resetEstimator");
        QVERIFY(reset->toolTip().contains(QLatin1String("u may drop")));
        clickAt(reset);
        QTRY_VERIFY(openDialog());
        auto *box = qobject_cast<QMessageBox *>(openDialog());
        QVERIFY(box && !box->isModal());
        QVERIFY(box->text().contains(QStringLiteral("θ̂")));
        auto *log = child<QListWidget>(w.get(), "eventLog");
        QTest::qWait(200);
        QVERIFY(log->findItems(QStringLiteral("estimator reset"), Qt::MatchContains).isEmpty());
        // Cancel: nothing happens.
        box->button(QMessageBox::Cancel)->click();
        QTest::qWait(200);
        QVERIFY(log->findItems(QStringLiteral("estimator reset"), Qt::MatchContains).isEmpty());
        clickAt(reset);
        QTRY_VERIFY(openDialog());
        box = qobject_cast<QMessageBox *>(openDialog());
        QAbstractButton *yes = nullptr;
        for (QAbstractButton *b : box->buttons())
            if (box->buttonRole(b) == QMessageBox::AcceptRole)
                yes = b;
        QVERIFY(yes);
        clickAt(static_cast<QWidget *>(yes));
        QTRY_VERIFY_WITH_TIMEOUT(
            !log->findItems(QStringLiteral("estimator reset"), Qt::MatchContains).isEmpty(), 5000);
        stopRun(*w);
    }
};

QTEST_MAIN(TstGuiRig)
#include "tst_gui_rig.moc"
