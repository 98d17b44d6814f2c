// The GUI as a lab's safety officer would accept it. A latched E-STOP in
// every state, a reset that starts nothing, questions bound to their run, screens that follow
// the loop, and records that say what happened. Driven as an operator would: keys and clicks
// through the window system path (QTest's QWindow overloads), the recorded CSV and events
// file read back with the tests' own CSV reader (not the program's).
#include "app/engine/engine.h"
#include "app/run_session.h"
#include "tests/common/csv_reader.h"
#include "tests/common/gui_fixture.h"
#include "tests/common/tuner_process.h"
#include "ui/dashboard.h"
#include "ui/param_editor.h"
#include "ui/plot_view.h"
#include "ui/tuning_panel.h"

#include <QAbstractSpinBox>
#include <QComboBox>
#include <QElapsedTimer>
#include <QJsonArray>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QMessageBox>
#include <QPointer>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>
#include <csignal>

using namespace riasmc;
using riasmc::test::child;
using riasmc::test::clickAt;
using riasmc::test::reveal;
using riasmc::ui::MainWindow;
using State = MainWindow::RunState;

namespace {

/// The rows of NAME.events.csv (t,k,kind,key,old,new,message), as a reader sees them.
struct Events
{
    test::CsvTable table;
    int size() const { return static_cast<int>(table.rows.size()); }
    QString kind(int r) const { return table.rows[r][table.column(QStringLiteral("kind"))]; }
    QString message(int r) const { return table.rows[r][table.column(QStringLiteral("message"))]; }
    long k(int r) const { return static_cast<long>(table.number(r, QStringLiteral("k"))); }
    /// The first row of kind (from row from on), or -1.
    int find(const QString &kindName, int from = 0) const
    {
        for (int r = from; r < size(); ++r)
            if (kind(r) == kindName)
                return r;
        return -1;
    }
    int count(const QString &kindName) const
    {
        int n = 0;
        for (int r = 0; r < size(); ++r)
            n += kind(r) == kindName;
        return n;
    }
    QString dump() const
    {
        QString out;
        for (const QStringList &row : table.rows)
            out += row.join(QLatin1Char(',')) + QLatin1Char('\n');
        return out;
    }
};

Events readEvents(const QString &csvPath)
{
    QString path = csvPath;
    path.chop(4); // ".csv"
    return Events{test::readCsvFile(path + QStringLiteral(".events.csv"))};
}

} // namespace

class TstGuiSafety : public QObject
{
    Q_OBJECT

    QTemporaryDir m_runs;

    std::unique_ptr<MainWindow>
    makeWindow(MainWindow::PaceChoice pace = MainWindow::PaceChoice::TenTimes,
               double duration = 600.0)
    {
        return test::makeMainWindow(m_runs.path(),
                                    {QStringLiteral("sma-setpoint-500g"), pace, duration});
    }

    /// The window the window system sends a key to: the focus window, else the main window.
    static void key(MainWindow &w, Qt::Key k, Qt::KeyboardModifiers mods = Qt::NoModifier)
    {
        QWindow *target = QGuiApplication::focusWindow();
        if (!target)
            target = w.windowHandle();
        QTest::keyClick(target, k, mods);
        QCoreApplication::processEvents();
    }

    static QLabel *stateLabel(MainWindow &w) { return child<QLabel>(&w, "runState"); }
    static QPushButton *button(MainWindow &w, const char *name)
    {
        return child<QPushButton>(&w, name);
    }
    static bool red(MainWindow &w)
    {
        return stateLabel(w)->styleSheet().contains(QLatin1String("#c62828"));
    }

    static void startByKey(MainWindow &w, long samples = 50)
    {
        key(w, Qt::Key_F5);
        QCOMPARE(w.state(), State::Running);
        QTRY_VERIFY_WITH_TIMEOUT(w.samplesSeen() > samples, 10000);
    }

    static void stopByKey(MainWindow &w)
    {
        key(w, Qt::Key_F5, Qt::ShiftModifier);
        QTRY_VERIFY_WITH_TIMEOUT(w.state() == State::Stopped, 10000);
    }

    /// Types text into a form field (spin box, line edit, editable combo) as a user would.
    static void typeInto(MainWindow &w, const char *name, const QString &text)
    {
        auto *field = child<QWidget>(&w, name);
        reveal(w, field);
        QWidget *target = field;
        if (auto *combo = qobject_cast<QComboBox *>(field); combo && combo->lineEdit())
            target = combo->lineEdit();
        clickAt(target);
        QTest::keyClick(target, Qt::Key_A, Qt::ControlModifier);
        QTest::keyClicks(target, text);
        QTest::keyClick(target, Qt::Key_Tab);
        QCoreApplication::processEvents();
    }

    /// With the E-STOP latched in state s: shown as latched, Start refused (by key and button),
    /// then Reset E-STOP starts nothing.
    /// A button of a side tab, shown (its tab laid out) and clicked.
    static void clickInTab(MainWindow &w, const char *name)
    {
        QPushButton *b = button(w, name);
        reveal(w, b);
        QTest::qWait(50); // the tab's first layout
        reveal(w, b);
        clickAt(b);
    }

    static void latchedThenReset(MainWindow &w, State s, const char *where)
    {
        key(w, Qt::Key_Escape);
        QVERIFY2(stateLabel(w)->text().contains(QLatin1String("E-STOP")),
                 qPrintable(QString::fromLatin1(where) + ": " + stateLabel(w)->text()));
        QVERIFY2(red(w), where);
        QVERIFY2(!button(w, "start")->isEnabled(), where);
        QVERIFY2(button(w, "resetEStop")->isEnabled(), where);
        key(w, Qt::Key_F5); // refused, said
        QTest::qWait(300);
        QCOMPARE(w.state(), s);
        QVERIFY2(w.lastMessage().contains(QLatin1String("E-STOP is latched")),
                 qPrintable(w.lastMessage()));
        clickAt(button(w, "resetEStop"));
        QTest::qWait(300); // nothing starts by itself
        QCOMPARE(w.state(), s);
        QVERIFY2(!stateLabel(w)->text().contains(QLatin1String("E-STOP")),
                 qPrintable(stateLabel(w)->text()));
        QVERIFY2(button(w, "start")->isEnabled(), where);
    }

private slots:
    void initTestCase()
    {
        test::initTestApp("tst_gui_safety", FAKE_PLUGIN_DIR);
        QVERIFY(m_runs.isValid());
    }

    void cleanup()
    {
        for (QWidget *t : QApplication::topLevelWidgets())
            if (qobject_cast<QDialog *>(t))
                t->close();
        QCoreApplication::processEvents();
    }

    // the E-STOP latches in every state (idle, connected, stopped, running, a tuning
    // search), is shown as latched, blocks Start until reset, and is in the events file: the
    // next run's begins with the E-STOPs pressed while no run was on (k = -1).
    void eStopLatchesInEveryState()
    {
        auto w = makeWindow();
        latchedThenReset(*w, State::Idle, "idle");
        clickInTab(*w, "deviceConnect");
        QCOMPARE(w->state(), State::Connected);
        latchedThenReset(*w, State::Connected, "connected");
        // Connect, Esc, F5: nothing runs, the output stays at 0 A.
        key(*w, Qt::Key_Escape);
        key(*w, Qt::Key_F5);
        QTest::qWait(1000);
        QCOMPARE(w->state(), State::Connected);
        QCOMPARE(w->samplesSeen(), 0L);
        clickAt(button(*w, "resetEStop"));
        startByKey(*w);
        // Running: latched at once, the run goes on recording with the safe output.
        key(*w, Qt::Key_Escape);
        QVERIFY(stateLabel(*w)->text().contains(QLatin1String("E-STOP")));
        QVERIFY(red(*w) && !button(*w, "start")->isEnabled());
        const long at = w->samplesSeen();
        QTRY_VERIFY_WITH_TIMEOUT(w->samplesSeen() > at + 100, 10000);
        QCOMPARE(w->lastOutput(), 0.0);
        // Stopped with the E-STOP latched: it stays latched, Start stays refused.
        stopByKey(*w);
        QVERIFY2(stateLabel(*w)->text().contains(QLatin1String("E-STOP")),
                 qPrintable(stateLabel(*w)->text()));
        QVERIFY(!button(*w, "start")->isEnabled());
        key(*w, Qt::Key_F5);
        QCOMPARE(w->state(), State::Stopped);
        clickAt(button(*w, "resetEStop"));
        QCOMPARE(w->state(), State::Stopped);
        const QString first = w->runCsvPath();
        latchedThenReset(*w, State::Stopped, "stopped");

        // The first run's events file begins with the three E-STOPs and resets before it.
        const Events ev = readEvents(first);
        QVERIFY2(ev.table.error.isEmpty(), qPrintable(ev.table.error));
        QVERIFY2(ev.size() >= 8, qPrintable(ev.dump()));
        for (int r = 0; r < 6; ++r) {
            QCOMPARE(ev.kind(r), QString::fromLatin1(r % 2 == 0 ? "estop" : "estop_reset"));
            QCOMPARE(ev.k(r), -1L);
            QVERIFY2(ev.message(r).contains(QLatin1String(r < 2 ? "IDLE" : "CONNECTED")),
                     qPrintable(ev.message(r)));
        }
        const int during = ev.find(QStringLiteral("estop"), 6);
        QVERIFY2(during > 0 && ev.k(during) >= 0, qPrintable(ev.dump()));
        // The CSV: from that E-STOP on, u is the safe 0 A and flagged.
        const test::CsvTable csv = test::readCsvFile(first);
        QVERIFY2(csv.error.isEmpty(), qPrintable(csv.error));
        int held = 0;
        for (int r = 0; r < csv.rows.size(); ++r)
            if (static_cast<long>(csv.number(r, QStringLiteral("k"))) >= ev.k(during)) {
                QCOMPARE(csv.number(r, QStringLiteral("u")), 0.0);
                QVERIFY(csv.rows[r][csv.column(QStringLiteral("flags"))].contains(
                    QLatin1String("estop")));
                ++held;
            }
        QVERIFY(held > 100);

        // The second run's file begins with the reset of the first run's E-STOP (after its
        // end), then the E-STOP and reset of the stopped state.
        startByKey(*w);
        stopByKey(*w);
        const Events second = readEvents(w->runCsvPath());
        QVERIFY2(second.size() >= 4 && second.kind(0) == QLatin1String("estop_reset") &&
                     second.kind(1) == QLatin1String("estop") && second.k(1) == -1 &&
                     second.message(1).contains(QLatin1String("STOPPED")),
                 qPrintable(second.dump()));

        // A tuning search: the E-STOP latches there too and blocks Start.
        ui::TuningPanel *panel = w->tuningPanel();
        panel->setScenarios({QStringLiteral("sma-load-200g")});
        panel->setMethod(QStringLiteral("lhs"));
        panel->setVariations(1);
        QString why;
        QVERIFY2(panel->startSearch(&why), qPrintable(why));
        key(*w, Qt::Key_Escape);
        QVERIFY(stateLabel(*w)->text().contains(QLatin1String("E-STOP")));
        key(*w, Qt::Key_F5);
        QCOMPARE(w->state(), State::Stopped);
        panel->stopSearch();
        QTRY_VERIFY_WITH_TIMEOUT(!panel->searching(), 120000);
        clickAt(button(*w, "resetEStop"));
        QCOMPARE(w->state(), State::Stopped);
    }

    // Reset E-STOP starts nothing: the output stays safe (held) until a deliberate
    // Resume (the Start button, F5), and the screen says which state it is in.
    void resetEStopStartsNothingUntilResume()
    {
        auto w = makeWindow();
        startByKey(*w, 200);
        key(*w, Qt::Key_Escape);
        QTRY_VERIFY(w->lastOutput() == 0.0);
        clickAt(button(*w, "resetEStop"));
        QVERIFY2(stateLabel(*w)->text().contains(QLatin1String("HELD")),
                 qPrintable(stateLabel(*w)->text()));
        QVERIFY(stateLabel(*w)->styleSheet().contains(QLatin1String("#ef6c00")));
        QCOMPARE(button(*w, "start")->text(), QStringLiteral("Resume (F5)"));
        QVERIFY(button(*w, "start")->isEnabled());
        QVERIFY(!button(*w, "resetEStop")->isEnabled());
        // At 10x, half a second is 5 s of the run: u stays at the safe 0 A all along.
        const long atReset = w->samplesSeen();
        QElapsedTimer clock;
        clock.start();
        while (clock.elapsed() < 500) {
            QTest::qWait(10);
            QCOMPARE(w->lastOutput(), 0.0);
        }
        QVERIFY(w->samplesSeen() > atReset + 100);
        key(*w, Qt::Key_F5); // Resume
        QCOMPARE(w->state(), State::Running);
        QCOMPARE(stateLabel(*w)->text(), QStringLiteral("RUNNING"));
        QCOMPARE(button(*w, "start")->text(), QStringLiteral("Start (F5)"));
        QTRY_VERIFY_WITH_TIMEOUT(w->lastOutput() > 0.0, 10000);
        stopByKey(*w);

        const Events ev = readEvents(w->runCsvPath());
        const int estop = ev.find(QStringLiteral("estop")),
                  reset = ev.find(QStringLiteral("estop_reset")),
                  resumed = ev.find(QStringLiteral("resumed"));
        QVERIFY2(estop >= 0 && reset >= 0 && resumed >= 0, qPrintable(ev.dump()));
        QVERIFY2(ev.k(estop) <= ev.k(reset) && ev.k(reset) + 100 < ev.k(resumed),
                 qPrintable(ev.dump()));
        QVERIFY(ev.message(reset).contains(QLatin1String("stays safe")));
        const test::CsvTable csv = test::readCsvFile(w->runCsvPath());
        int held = 0, live = 0;
        for (int r = 0; r < csv.rows.size(); ++r) {
            const long k = static_cast<long>(csv.number(r, QStringLiteral("k")));
            const double u = csv.number(r, QStringLiteral("u"));
            if (k >= ev.k(estop) && k < ev.k(resumed)) {
                QCOMPARE(u, 0.0);
                ++held;
            } else if (k > ev.k(resumed)) {
                live += u > 0.0;
            }
        }
        QVERIFY(held > 100);
        QVERIFY(live > 0);
    }

    // a question asked for one run is void after it: it closes when its run ends,
    // and nothing of it acts on the next run.
    void aQuestionIsBoundToItsRun()
    {
        auto w = makeWindow();
        startByKey(*w);
        clickAt(button(*w, "resetEstimator"));
        QPointer<QMessageBox> box;
        QTRY_VERIFY([&] {
            for (QWidget *t : QApplication::topLevelWidgets())
                if (auto *b = qobject_cast<QMessageBox *>(t); b && b->isVisible())
                    box = b;
            return !box.isNull();
        }());
        QVERIFY(box->text().contains(QLatin1String("run 1")));
        clickAt(button(*w, "stop")); // run A ends with the question open
        QTRY_VERIFY_WITH_TIMEOUT(w->state() == State::Stopped, 10000);
        QTRY_VERIFY_WITH_TIMEOUT(box.isNull() || !box->isVisible(), 5000);
        w->activateWindow();
        QVERIFY(QTest::qWaitForWindowActive(w.get()));
        startByKey(*w); // run B
        if (box) {      // the old code kept it open: answering it now must not reset run B
            for (QAbstractButton *b : box->buttons())
                if (box->buttonRole(b) == QMessageBox::AcceptRole)
                    clickAt(b);
        }
        QTest::qWait(300);
        stopByKey(*w);
        const Events ev = readEvents(w->runCsvPath());
        QVERIFY2(ev.count(QStringLiteral("estimator_reset")) == 0, qPrintable(ev.dump()));
        auto *log = child<QListWidget>(w.get(), "eventLog");
        QVERIFY(log->findItems(QStringLiteral("estimator reset"), Qt::MatchContains).isEmpty());
    }

    // a device fault: state, colour and message follow the loop, for every backend
    // (the fake device, the serial simulator hung up, the EtherCAT simulator frozen and
    // killed); Quit after the segment is gone is quick.
    void faultShownAsTheLoopFaults_data()
    {
        QTest::addColumn<QString>("how");
        QTest::newRow("fake") << QStringLiteral("fake");
        QTest::newRow("serial hung up") << QStringLiteral("serial");
        QTest::newRow("ethercat frozen") << QStringLiteral("ethercat-freeze");
        QTest::newRow("ethercat killed") << QStringLiteral("ethercat-kill");
    }
    void faultShownAsTheLoopFaults()
    {
        QFETCH(QString, how);
        auto w = makeWindow(MainWindow::PaceChoice::RealTime);
        auto *backend = child<QComboBox>(w.get(), "deviceBackend");
        test::SimulatorProcess sim;
        if (how == QLatin1String("fake")) {
            backend->setCurrentIndex(backend->findData(QStringLiteral("fake")));
            typeInto(*w, "device_fail_at", QStringLiteral("3000"));
        } else if (how == QLatin1String("serial")) {
            backend->setCurrentIndex(backend->findData(QStringLiteral("serial")));
            const QString line = sim.start(QStringLiteral(RIASMC_BIN_DIR "/riasmc-serial-sim"),
                                           {"--plant", "sma"}, "PTY ");
            QVERIFY2(!line.isEmpty(), qPrintable(sim.output()));
            typeInto(*w, "device_watchdog_ms", QStringLiteral("1000")); // a loaded machine
            typeInto(*w, "device_port", line.mid(4).trimmed());
        } else {
            backend->setCurrentIndex(backend->findData(QStringLiteral("ethercat")));
            int port = 0;
            for (int attempt = 0; attempt < 5 && !port; ++attempt) {
                const int p = 35000 + static_cast<int>(QCoreApplication::applicationPid() % 2000) +
                              attempt * 7;
                if (!sim.start(QStringLiteral(RIASMC_BIN_DIR "/riasmc-ethercat-sim"),
                               {"--plant", "sma", "--status", "0", "--udp",
                                QStringLiteral("127.0.0.1:%1").arg(p)},
                               "riasmc-ethercat-sim: serving")
                         .isEmpty())
                    port = p;
                else
                    sim.stop();
            }
            QVERIFY2(port, qPrintable(sim.output()));
            typeInto(*w, "device_port", QString::number(port));
            // Patient with a loaded machine's late replies (as tst_ethercat_cli's clean runs).
            typeInto(*w, "device_frame_timeout_us", QStringLiteral("20000"));
            typeInto(*w, "device_sm_watchdog_ms", QStringLiteral("1000"));
        }
        startByKey(*w, 200);
        QVERIFY(stateLabel(*w)->text() == QLatin1String("RUNNING"));
        QElapsedTimer clock;
        clock.start();
        if (how == QLatin1String("serial") || how == QLatin1String("ethercat-kill"))
            sim.stop();
        else if (how == QLatin1String("ethercat-freeze"))
            QVERIFY(::kill(static_cast<pid_t>(sim.pid()), SIGSTOP) == 0);
        // The loop's end, then the screen: polled as often as the event loop allows.
        qint64 loopEnded = -1, shown = -1;
        while (clock.elapsed() < 20000 && shown < 0) {
            QTest::qWait(1);
            if (loopEnded < 0 && w->session() && w->session()->engine().finished())
                loopEnded = clock.elapsed();
            if (stateLabel(*w)->text().contains(QLatin1String("FAULT")))
                shown = clock.elapsed();
        }
        if (how == QLatin1String("ethercat-freeze"))
            ::kill(static_cast<pid_t>(sim.pid()), SIGCONT);
        qInfo("%s: the loop ended %lld ms after the segment went, FAULT shown at %lld ms",
              qPrintable(how), loopEnded, shown);
        QVERIFY2(shown >= 0, qPrintable(stateLabel(*w)->text()));
        QVERIFY(red(*w));
        QCOMPARE(w->state(), State::Fault);
        QVERIFY2(w->lastMessage().contains(QLatin1String("record so far is kept")),
                 qPrintable(w->lastMessage()));
        // The loop's end reaches the screen at the next frames (30 ms each), not seconds later
        // (the device's close waited 4.5 s for a frozen EtherCAT segment on the GUI thread).
        QVERIFY2(loopEnded < 0 || shown - loopEnded < 1000,
                 qPrintable(QStringLiteral("%1 ms").arg(shown - loopEnded)));
        // Detected by the device's own watchdog (1 s serial, 10 x 20 ms EtherCAT) and shown.
        if (how != QLatin1String("fake")) // (the fake device fails at its cycle 3000)
            QVERIFY2(shown < 2500, qPrintable(QStringLiteral("%1 ms").arg(shown)));
        // The record: the fault row has no made-up measurement, its last event says how the run
        // ended.
        const test::CsvTable csv = test::readCsvFile(w->runCsvPath());
        QVERIFY2(csv.error.isEmpty(), qPrintable(csv.error));
        const int last = static_cast<int>(csv.rows.size()) - 1;
        QVERIFY(last > 100);
        const QString flags = csv.rows[last][csv.column(QStringLiteral("flags"))];
        QVERIFY2(flags.contains(QLatin1String("safe_output")), qPrintable(flags));
        if (flags.contains(QLatin1String("device_error"))) { // the read failed
            QVERIFY2(csv.rows[last][csv.column(QStringLiteral("y"))] == QLatin1String("nan"),
                     qPrintable(csv.rows[last].join(QLatin1Char(','))));
        }
        const Events ev = readEvents(w->runCsvPath());
        QVERIFY2(ev.size() >= 2 && ev.kind(ev.size() - 1) == QLatin1String("run_end") &&
                     ev.message(ev.size() - 1).contains(QLatin1String("fault")),
                 qPrintable(ev.dump()));
        QCOMPARE(ev.count(QStringLiteral("run_end")), 1);
        // Quit after the segment is gone.
        QElapsedTimer quit;
        quit.start();
        w->close();
        w.reset();
        qInfo("%s: Quit took %lld ms", qPrintable(how), quit.elapsed());
        QVERIFY2(quit.elapsed() < 500, qPrintable(QStringLiteral("%1 ms").arg(quit.elapsed())));
    }

    // Quit while the EtherCAT segment is frozen mid-run (the loop has not faulted
    // yet): Ctrl+Q asks (a run on hardware), and from the click on the question's Quit the
    // window is closed and the device released in under 0.3 s (it took 4.65 s once).
    void quitWithAFrozenSegmentIsQuick()
    {
        auto w = makeWindow(MainWindow::PaceChoice::RealTime);
        auto *backend = child<QComboBox>(w.get(), "deviceBackend");
        backend->setCurrentIndex(backend->findData(QStringLiteral("ethercat")));
        test::SimulatorProcess sim;
        const int port = 37000 + static_cast<int>(QCoreApplication::applicationPid() % 2000);
        QVERIFY2(!sim.start(QStringLiteral(RIASMC_BIN_DIR "/riasmc-ethercat-sim"),
                            {"--plant", "sma", "--status", "0", "--udp",
                             QStringLiteral("127.0.0.1:%1").arg(port)},
                            "riasmc-ethercat-sim: serving")
                      .isEmpty(),
                 qPrintable(sim.output()));
        typeInto(*w, "device_port", QString::number(port));
        typeInto(*w, "device_frame_timeout_us", QStringLiteral("20000"));
        typeInto(*w, "device_sm_watchdog_ms", QStringLiteral("1000"));
        typeInto(*w, "device_lost_frame_limit", QStringLiteral("1000")); // no fault first
        startByKey(*w, 200);
        const QString csv = w->runCsvPath();
        // Ctrl+Q: asked first (the run on ethercat is stopped), the window stays meanwhile.
        key(*w, Qt::Key_Q, Qt::ControlModifier);
        QMessageBox *box = test::shownWindow<QMessageBox>("quitBox");
        QVERIFY2(box, "no question before quitting a hardware run");
        QVERIFY2(box->text().contains(QLatin1String("run on ethercat is stopped")),
                 qPrintable(box->text()));
        QVERIFY(w->isVisible());
        QAbstractButton *yes = nullptr;
        for (QAbstractButton *b : box->buttons())
            if (b->text() == QLatin1String("Quit"))
                yes = b;
        QVERIFY(yes);
        // The segment freezes while the question is open; Quit is answered before the
        // engine's watchdog (50 cycles, 0.25 s) ends the run.
        QVERIFY(::kill(static_cast<pid_t>(sim.pid()), SIGSTOP) == 0);
        QTest::qWait(100);
        QCOMPARE(w->state(), State::Running);
        QElapsedTimer quit;
        quit.start();
        clickAt(yes); // the run stopped, the device closed, the window closed: in this click
        const qint64 ms = quit.elapsed();
        const bool closed = !w->isVisible() && !w->session();
        w.reset();
        ::kill(static_cast<pid_t>(sim.pid()), SIGCONT);
        QVERIFY2(closed, "Quit answered, the window still open or its device still held");
        qInfo("Quit with the segment frozen took %lld ms", ms);
        // With 20 ms frame timeouts: 60-170 ms on the loaded 2-core test machine; a master
        // that waits out 8 growing timeouts per command on a silent segment took 390-430 ms
        // (the application exits within 0.5 s of Quit: the bound).
        QVERIFY2(ms < 300, qPrintable(QStringLiteral("%1 ms").arg(ms)));
        const Events ev = readEvents(csv);
        QVERIFY2(ev.size() >= 1 && ev.kind(ev.size() - 1) == QLatin1String("run_end") &&
                     ev.message(ev.size() - 1).contains(QLatin1String("application was closed")),
                 qPrintable(ev.dump()));
    }

    // a baseline controller's form says, during its run, that Apply changes the
    // running loop.
    void baselineFormSaysApplyReachesTheRunningLoop()
    {
        auto w = makeWindow();
        QVERIFY(test::pickItem(child<QComboBox>(w.get(), "controllerType"), QStringLiteral("pid")));
        auto *target = child<QLabel>(w.get(), "pid_paramTarget");
        QVERIFY(target->text().contains(QLatin1String("No run")));
        startByKey(*w);
        QVERIFY2(target->text().contains(QLatin1String("running loop")),
                 qPrintable(target->text()));
        stopByKey(*w);
        QVERIFY(target->text().contains(QLatin1String("No run")));
    }

    // the u plot's limit line is the limit in force (u_max applied live).
    void limitLineIsTheOneInForce()
    {
        auto w = makeWindow();
        ui::PlotView *u = w->dashboard()->plots().at(1);
        QCOMPARE(u->limitHigh(), 0.4);
        startByKey(*w);
        typeInto(*w, "uMax", QStringLiteral("0.35"));
        clickAt(button(*w, "applyParams"));
        QTRY_COMPARE_WITH_TIMEOUT(u->limitHigh(), 0.35, 5000);
        QVERIFY2(u->title().contains(QLatin1String("limits")), qPrintable(u->title()));
        stopByKey(*w);
        // The next run starts with the applied value: drawn from its start.
        startByKey(*w);
        QCOMPARE(u->limitHigh(), 0.35);
        stopByKey(*w);
    }

    // an overlaid run is drawn (after a preset is loaded in the "all" window,
    // after Connect) with its events' markers; a new Connect leaves nothing of the last run.
    void overlaysDrawnWithTheirMarkersAndNothingStale()
    {
        auto w = makeWindow();
        startByKey(*w, 200);
        key(*w, Qt::Key_Escape);
        QTest::qWait(100);
        clickAt(button(*w, "resetEStop"));
        QTest::qWait(100);
        key(*w, Qt::Key_F5); // Resume
        QTest::qWait(100);
        stopByKey(*w);
        const QString recorded = w->runCsvPath();
        // The GUI again, on the recorded run: one main window at a time, as the program
        // makes it (a second one would make F5, an application-wide shortcut, ambiguous).
        w.reset();

        auto w2 = makeWindow();
        ui::Dashboard *d = w2->dashboard();
        QString error;
        QVERIFY2(w2->openOverlay(recorded, &error), qPrintable(error));
        QVERIFY(d->pointsDrawn() > 0);
        // Its E-STOP, reset and resume are on the plots, dotted in its colour.
        QVERIFY2(d->overlayMarkerCount() >= 3,
                 qPrintable(QString::number(d->overlayMarkerCount())));
        QCOMPARE(d->markerCount(), 0);
        w2->frame();
        QVERIFY(!d->plots().front()->markerLabelRects().isEmpty());
        // A preset loaded in the "all" window: still drawn.
        d->setWindow(ui::Dashboard::Window::All);
        QVERIFY(test::pickItem(child<QComboBox>(w2.get(), "preset"),
                               QStringLiteral("sma-setpoint-700g")));
        QCOMPARE(d->overlayCount(), 1);
        QVERIFY2(d->pointsDrawn() > 0, "overlay listed but not drawn after loading a preset");
        // ... and after Connect.
        clickInTab(*w2, "deviceConnect");
        QCOMPARE(w2->state(), State::Connected);
        QVERIFY2(d->pointsDrawn() > 0, "overlay listed but not drawn after Connect");
        QVERIFY(d->overlayMarkerCount() >= 3);
        clickInTab(*w2, "deviceDisconnect");

        // after a fault and a new Connect, nothing of the old run stays drawn.
        child<QPushButton>(w2.get(), "clearOverlays")->click();
        auto *backend = child<QComboBox>(w2.get(), "deviceBackend");
        backend->setCurrentIndex(backend->findData(QStringLiteral("fake")));
        typeInto(*w2, "device_fail_at", QStringLiteral("300"));
        key(*w2, Qt::Key_F5);
        QTRY_VERIFY2_WITH_TIMEOUT(w2->state() == State::Fault, qPrintable(w2->lastMessage()),
                                  20000);
        w2->frame();
        QVERIFY(d->markerCount() >= 1); // the fault's
        QVERIFY(!d->plots().front()->markerLabelRects().isEmpty());
        QVERIFY(d->pointsDrawn() > 0);
        clickInTab(*w2, "deviceConnect");
        QCOMPARE(w2->state(), State::Connected);
        QCoreApplication::processEvents();
        QCOMPARE(d->markerCount(), 0);
        for (ui::PlotView *p : d->plots()) {
            QVERIFY2(p->markerLabelRects().isEmpty(), qPrintable(p->objectName()));
            QVERIFY2(p->pointsDrawn() == 0, qPrintable(p->objectName()));
        }
        clickInTab(*w2, "deviceDisconnect");
    }

    // the Tuning tab's overlaid pick names its scenario, a new search does not add
    // another copy, and its details and Load into editor are cleared while it runs.
    void tuningOverlayNamedOnceAndClearedByANewSearch()
    {
        auto w = makeWindow();
        ui::TuningPanel *panel = w->tuningPanel();
        child<QTabWidget>(w.get(), "sideTabs")->setCurrentWidget(panel);
        panel->setScenarios({QStringLiteral("sma-load-200g")});
        panel->setMethod(QStringLiteral("lhs"));
        panel->setVariations(1);
        auto *budget = child<QSpinBox>(w.get(), "tuneBudget");
        budget->setFocus();
        QTest::keyClick(budget, Qt::Key_A, Qt::ControlModifier);
        QTest::keyClicks(budget, QStringLiteral("8"));
        QTest::keyClick(budget, Qt::Key_Tab);
        auto *progress = child<QProgressBar>(w.get(), "tuneProgress");
        for (int search = 0; search < 2; ++search) {
            QSignalSpy finished(panel, &ui::TuningPanel::searchFinished);
            clickAt(child<QPushButton>(w.get(), "tuneStart"));
            QVERIFY(panel->searching());
            // Nothing of the last search while this one runs, the progress out of
            // this search's budget.
            QVERIFY2(!panel->detailsText().contains(QLatin1String("Evaluation")),
                     qPrintable(panel->detailsText()));
            QVERIFY(!child<QPushButton>(w.get(), "tuneLoad")->isEnabled());
            QCOMPARE(progress->maximum(), 8);
            QCOMPARE(w->dashboard()->overlayCount(), 0);
            QTRY_VERIFY_WITH_TIMEOUT(finished.count() == 1, 240000);
            QTRY_VERIFY_WITH_TIMEOUT(w->dashboard()->overlayCount() == 1, 60000);
            const QString name = w->dashboard()->overlayNames().value(0);
            QVERIFY2(name.contains(QLatin1String("on sma-load-200g")), qPrintable(name));
        }
    }

    // the Tuning progress reads the same on both sides of the bar's edge (white
    // text over the bar and dark beside it made "26 / 48" read "26 / 43").
    void tuningProgressReadsItsNumbers()
    {
        auto w = makeWindow();
        ui::TuningPanel *panel = w->tuningPanel();
        child<QTabWidget>(w.get(), "sideTabs")->setCurrentWidget(panel);
        auto *bar = child<QProgressBar>(w.get(), "tuneProgress");
        QTest::qWait(50);
        bar->setFormat(QStringLiteral("%v / %m")); // as a search shows it
        bar->setRange(0, 48);
        bar->setValue(26);
        QCOMPARE(bar->text(), QStringLiteral("26 / 48"));
        const QImage image = bar->grab().toImage();
        // Over the filled part no pixel is near white: the text is one dark colour.
        const int edge = static_cast<int>(image.width() * 26.0 / 48.0);
        int white = 0;
        for (int x = 4; x < edge - 4; ++x)
            for (int y = 4; y < image.height() - 4; ++y)
                white += image.pixelColor(x, y).lightness() > 235;
        QVERIFY2(white == 0, qPrintable(QStringLiteral("%1 white pixels over the bar").arg(white)));
    }

    // a GUI run's meta.json names what differs from its preset as overrides.
    void guiRunRecordsItsOverrides()
    {
        auto w = makeWindow();
        typeInto(*w, "epsilon", QStringLiteral("0.25"));
        clickAt(button(*w, "applyParams"));
        startByKey(*w);
        stopByKey(*w);
        const test::CsvTable csv = test::readCsvFile(w->runCsvPath());
        const QJsonArray overrides = csv.meta.value(QLatin1String("overrides")).toArray();
        QVERIFY2(overrides.contains(QStringLiteral("controller.epsilon=0.25")),
                 qPrintable(QJsonDocument(csv.meta).toJson()));
        // As many as the preset's "modified" says, and nothing else.
        QCOMPARE(overrides.size(), w->modifications().size());
        QCOMPARE(csv.meta.value(QLatin1String("override_values"))
                     .toObject()
                     .value(QLatin1String("controller.epsilon"))
                     .toDouble(),
                 0.25);
    }

    // every run ends with one event saying how: Stop, completion, Quit (a fault:
    // faultShownAsTheLoopFaults).
    void everyRunEndsWithOneEvent()
    {
        auto w = makeWindow(MainWindow::PaceChoice::Fast, 2.0);
        key(*w, Qt::Key_F5);
        QTRY_VERIFY_WITH_TIMEOUT(w->state() == State::Stopped, 20000);
        Events ev = readEvents(w->runCsvPath());
        QVERIFY2(ev.count(QStringLiteral("run_end")) == 1 &&
                     ev.kind(ev.size() - 1) == QLatin1String("run_end") &&
                     ev.message(ev.size() - 1).startsWith(QLatin1String("run completed")),
                 qPrintable(ev.dump()));
        w->setPace(MainWindow::PaceChoice::TenTimes);
        w->setDuration(600.0);
        startByKey(*w);
        stopByKey(*w);
        ev = readEvents(w->runCsvPath());
        QVERIFY2(ev.count(QStringLiteral("run_end")) == 1 &&
                     ev.kind(ev.size() - 1) == QLatin1String("run_end") &&
                     ev.message(ev.size() - 1).contains(QLatin1String("stopped by the operator")),
                 qPrintable(ev.dump()));
        startByKey(*w);
        const QString csv = w->runCsvPath();
        w->close(); // Quit with the run on
        w.reset();
        ev = readEvents(csv);
        QVERIFY2(ev.count(QStringLiteral("run_end")) == 1 &&
                     ev.message(ev.size() - 1).contains(QLatin1String("application was closed")),
                 qPrintable(ev.dump()));
    }
};

QTEST_MAIN(TstGuiSafety)
#include "tst_gui_safety.moc"
