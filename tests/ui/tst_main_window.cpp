// The main window driven as a user would (offscreen): real widgets, real clicks and keys,
// a real run of the simulated SMA rig (10x real time) and of the fake device plugin.
#include "app/run_session.h"
#include "tests/common/csv_reader.h"
#include "tests/common/gui_fixture.h"
#include "tests/common/tuner_process.h"
#include "ui/dashboard.h"
#include "ui/device_panel.h"
#include "ui/main_window.h"
#include "ui/param_editor.h"
#include "ui/series_store.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QHostAddress>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QPushButton>
#include <QSettings>
#include <QSpinBox>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QUdpSocket>
#include <QtTest>

using namespace riasmc;
using riasmc::test::child;
using riasmc::ui::MainWindow;

class TstMainWindow : public QObject
{
    Q_OBJECT

    QTemporaryDir m_runs;

    /// Replaces a line edit's text by typing, as a user would.
    static void typeInto(QLineEdit *edit, const QString &text)
    {
        edit->setFocus();
        QTest::keyClick(edit, Qt::Key_A, Qt::ControlModifier);
        QTest::keyClick(edit, Qt::Key_Backspace);
        QTest::keyClicks(edit, text);
    }

    std::unique_ptr<MainWindow> makeWindow(MainWindow::PaceChoice pace)
    {
        test::WindowSetup setup;
        setup.pace = pace;
        setup.waitActive = false;
        return test::makeMainWindow(m_runs.path(), setup);
    }

    static void startByClick(MainWindow &w)
    {
        QTest::mouseClick(child<QPushButton>(&w, "start"), Qt::LeftButton);
        QVERIFY2(w.state() == MainWindow::RunState::Running, qPrintable(w.lastMessage()));
    }

    static void stopAndWait(MainWindow &w)
    {
        QTest::mouseClick(child<QPushButton>(&w, "stop"), Qt::LeftButton);
        QTRY_VERIFY_WITH_TIMEOUT(w.state() == MainWindow::RunState::Stopped, 20000);
    }

private slots:
    void initTestCase()
    {
        test::initTestApp("tst_main_window", FAKE_PLUGIN_DIR);
        QVERIFY(m_runs.isValid());
    }

    void startDataReachesPlotsThenStop()
    {
        auto w = makeWindow(MainWindow::PaceChoice::TenTimes);
        startByClick(*w);
        QVERIFY(child<QLabel>(w.get(), "runState")->text().contains(QLatin1String("RUNNING")));
        QTRY_VERIFY_WITH_TIMEOUT(w->dashboard()->store().size() > 200, 20000);
        QTRY_VERIFY_WITH_TIMEOUT(w->dashboard()->pointsDrawn() > 100, 10000);
        // Every plot got points: y with y*, u, theta (4 components), sigma, zeta, chi/lambda/s.
        for (ui::PlotView *p : w->dashboard()->plots())
            QVERIFY2(p->pointsDrawn() > 0, qPrintable(p->objectName()));
        QVERIFY(w->metrics().samples > 0);
        stopAndWait(*w);
        QVERIFY(QFile::exists(w->runCsvPath()));
        QVERIFY(child<QPushButton>(w.get(), "start")->isEnabled());
        QVERIFY(!child<QPushButton>(w.get(), "stop")->isEnabled());
    }

    void closingTheWindowEndsTheRunAndKeepsTheRecord()
    {
        auto w = makeWindow(MainWindow::PaceChoice::TenTimes);
        startByClick(*w);
        QTRY_VERIFY_WITH_TIMEOUT(w->samplesSeen() > 100, 20000);
        const QString csv = w->runCsvPath();
        QVERIFY(w->close());
        QVERIFY(!w->session());
        QVERIFY(QFile::exists(csv)); // closed and renamed, not left as .part
        QVERIFY(!QFile::exists(csv + QStringLiteral(".part")));
        QVERIFY(test::readCsvFile(csv).rows.size() > 100);
    }

    void eStopHoldsTheSafeOutput()
    {
        auto w = makeWindow(MainWindow::PaceChoice::TenTimes);
        startByClick(*w);
        // The SMA controller drives the heating current hard from the start.
        QTRY_VERIFY_WITH_TIMEOUT(w->samplesSeen() > 100 && w->lastOutput() > 0.05, 20000);
        QTest::keyClick(w.get(), Qt::Key_Escape); // the E-STOP shortcut
        QVERIFY(child<QLabel>(w.get(), "runState")->text().contains(QLatin1String("E-STOP")));
        const long at = w->samplesSeen();
        // Enough samples that the ones made before the E-STOP and drained late (a busy GUI
        // thread at 10x) are out of the last 300.
        QTRY_VERIFY_WITH_TIMEOUT(w->samplesSeen() > at + 1500, 30000);
        // The last 300 samples shown: all at the safe output (0 A), the run still recording.
        // (The plots drain the loop's samples a frame or more behind it: under load the
        // E-STOP's sample can be among the last 400 drained, so this waits for 300 after it.)
        const ui::SeriesStore &store = w->dashboard()->store();
        auto lastAtSafeOutput = [&store] {
            if (store.size() < 300)
                return false;
            for (std::size_t i = store.size() - 300; i < store.size(); ++i)
                if (store.value(ui::SeriesStore::U, i) != 0.0f)
                    return false;
            return true;
        };
        QTRY_VERIFY_WITH_TIMEOUT(lastAtSafeOutput(), 20000);
        QCOMPARE(w->state(), MainWindow::RunState::Running);
        QTRY_VERIFY(w->dashboard()->markerCount() >= 1); // "E-STOP" marker
        QTest::mouseClick(child<QPushButton>(w.get(), "resetEStop"), Qt::LeftButton);
        QTest::qWait(200); // the reset starts nothing (ISO 13850): still the safe output
        QCOMPARE(w->lastOutput(), 0.0);
        QTest::mouseClick(child<QPushButton>(w.get(), "start"), Qt::LeftButton); // Resume
        QTRY_VERIFY_WITH_TIMEOUT(w->lastOutput() > 0.0, 20000);
        stopAndWait(*w);
    }

    void invalidEpsilonShowsWhyAndDisablesApply()
    {
        auto w = makeWindow(MainWindow::PaceChoice::TenTimes);
        startByClick(*w);
        auto *epsilon = child<QLineEdit>(w.get(), "epsilon");
        auto *apply = child<QPushButton>(w.get(), "applyParams");
        typeInto(epsilon, QStringLiteral("0.5"));
        QVERIFY(apply->isEnabled());
        typeInto(epsilon, QStringLiteral("2.5"));
        const QString message = child<QLabel>(w.get(), "paramMessage")->text();
        QVERIFY2(message.contains(QLatin1String("epsilon = 2.5 is invalid")), qPrintable(message));
        QVERIFY2(message.contains(QLatin1String("0 < epsilon <= 2")), qPrintable(message));
        QVERIFY(!apply->isEnabled());
        QTest::keyClick(w.get(), Qt::Key_Return, Qt::ControlModifier); // the Apply shortcut
        QCOMPARE(w->paramEditor()->applied().epsilon, 0.3);
        // The running loop keeps its value.
        QTest::qWait(100);
        QVERIFY(w->session());
        QCOMPARE(riasmcParamTable().toParams(w->session()->engine().currentParams()).epsilon, 0.3);
        QVERIFY(!w->paramEditor()->edited().has_value());
        QTest::mouseClick(child<QPushButton>(w.get(), "revertParams"), Qt::LeftButton);
        QCOMPARE(epsilon->text(), QStringLiteral("0.3"));
        stopAndWait(*w);
    }

    void gammaAsPolesReachesTheController()
    {
        auto w = makeWindow(MainWindow::PaceChoice::TenTimes);
        // Γ is used by the online weights only (greyed with fixed weights): choose them.
        child<QComboBox>(w.get(), "weights")->setCurrentIndex(0);
        QTest::mouseClick(child<QPushButton>(w.get(), "applyParams"), Qt::LeftButton);
        QVERIFY(!w->paramEditor()->applied().fixedWeights);
        startByClick(*w);
        QTRY_VERIFY_WITH_TIMEOUT(w->samplesSeen() > 100, 20000);
        auto *poles = child<QLineEdit>(w.get(), "gammaPoles");
        auto *coefficients = child<QLineEdit>(w.get(), "gammaCoefficients");
        QCOMPARE(poles->text(), QStringLiteral("0.97"));
        typeInto(poles, QStringLiteral("0.9, 0.8"));
        QCOMPARE(coefficients->text(), QStringLiteral("1, -1.7, 0.72"));
        QVERIFY(child<QLabel>(w.get(), "gammaRoots")->text().contains(QLatin1String("stable")));
        // An unstable pole is refused with the reason, Apply disabled.
        typeInto(poles, QStringLiteral("1.2, 0.5"));
        QVERIFY(!child<QPushButton>(w.get(), "applyParams")->isEnabled());
        QVERIFY(child<QLabel>(w.get(), "paramMessage")->text().contains(QLatin1String("gamma")));
        typeInto(poles, QStringLiteral("0.9, 0.8"));
        QTest::mouseClick(child<QPushButton>(w.get(), "applyParams"), Qt::LeftButton);
        QCOMPARE(w->paramEditor()->applied().gamma.size(), 3);
        QTRY_VERIFY_WITH_TIMEOUT(w->dashboard()->markerCount() >= 1, 20000);
        stopAndWait(*w);

        const test::CsvTable events = test::readCsvFile(w->runEventsPath());
        QVERIFY2(events.error.isEmpty(), qPrintable(events.error));
        const int kind = events.column(QStringLiteral("kind"));
        const int key = events.column(QStringLiteral("key"));
        const int now = events.column(QStringLiteral("new"));
        QVERIFY(kind >= 0 && key >= 0 && now >= 0);
        bool found = false;
        for (const QStringList &row : events.rows)
            if (row[kind] == QLatin1String("param_applied") &&
                row[key] == QLatin1String("controller.gamma") &&
                row[now] == QLatin1String("[1, -1.7, 0.72]"))
                found = true;
        QVERIFY2(found, "the applied Γ is not in the run's event log");
    }

    // The baselines are tuned live too: the PID's K_p edited and applied while it
    // runs reaches the loop and the run's event log under its preset key.
    void pidGainAppliedDuringTheRun()
    {
        auto w = makeWindow(MainWindow::PaceChoice::TenTimes);
        auto *type = child<QComboBox>(w.get(), "controllerType");
        QVERIFY(test::pickItem(type, QStringLiteral("pid")));
        QCOMPARE(w->controllerType(), QStringLiteral("pid"));
        // One form in the Parameters tab, the PID's: the RIASMC's (which drives nothing now)
        // no longer takes half the tab's height at 1024x700.
        child<QTabWidget>(w.get(), "sideTabs")->setCurrentIndex(0);
        QVERIFY(child<QLineEdit>(w.get(), "pid_kp")->isVisible());
        QVERIFY(!child<QLineEdit>(w.get(), "epsilon")->isVisible());
        startByClick(*w);
        QTRY_VERIFY_WITH_TIMEOUT(w->samplesSeen() > 20, 20000);
        auto *kp = child<QLineEdit>(w.get(), "pid_kp");
        QVERIFY(kp->isEnabled());
        typeInto(kp, QStringLiteral("-3"));
        QVERIFY(!child<QPushButton>(w.get(), "pid_applyParams")->isEnabled()); // refused
        QVERIFY(child<QLabel>(w.get(), "pid_paramMessage")
                    ->text()
                    .contains(QLatin1String("controller.pid.kp = -3 is invalid")));
        typeInto(kp, QStringLiteral("12"));
        QTest::mouseClick(child<QPushButton>(w.get(), "pid_applyParams"), Qt::LeftButton);
        QTRY_VERIFY_WITH_TIMEOUT(w->dashboard()->markerCount() >= 1, 20000);
        stopAndWait(*w);
        const test::CsvTable events = test::readCsvFile(w->runEventsPath());
        QVERIFY2(events.error.isEmpty(), qPrintable(events.error));
        const int kind = events.column(QStringLiteral("kind"));
        const int key = events.column(QStringLiteral("key"));
        const int old = events.column(QStringLiteral("old"));
        const int now = events.column(QStringLiteral("new"));
        bool found = false;
        for (const QStringList &row : events.rows)
            found = found || (row[kind] == QLatin1String("param_applied") &&
                              row[key] == QLatin1String("controller.pid.kp") &&
                              row[old] == QLatin1String("15") && row[now] == QLatin1String("12"));
        QVERIFY2(found, "the applied K_p is not in the run's event log");
        // The RIASMC's own plots say why they are empty; y and u are drawn.
        w->dashboard()->replot();
        const QList<ui::PlotView *> plots = w->dashboard()->plots();
        for (int i = 0; i < plots.size(); ++i)
            QVERIFY2(plots[i]->emptyNoteShown() == (i >= 2), qPrintable(plots[i]->objectName()));
        // Back to the RIASMC: its form again, the PID's hidden.
        QVERIFY(test::pickItem(type, QStringLiteral("riasmc")));
        QVERIFY(child<QLineEdit>(w.get(), "epsilon")->isVisible());
        QVERIFY(child<QLineEdit>(w.get(), "epsilon")->isEnabled());
        QVERIFY(!child<QLineEdit>(w.get(), "pid_kp")->isVisible());
    }

    void exportCsvAndOverlay()
    {
        auto w = makeWindow(MainWindow::PaceChoice::Fast);
        w->setDuration(2.0);
        startByClick(*w);
        QTRY_VERIFY_WITH_TIMEOUT(w->state() == MainWindow::RunState::Stopped, 10000);
        const QString path = m_runs.filePath(QStringLiteral("export/run.csv"));
        QDir().mkpath(QFileInfo(path).path());
        QString error;
        QVERIFY2(w->exportCsv(path, &error), qPrintable(error));
        const test::CsvTable t = test::readCsvFile(path);
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        for (const char *c : {"k", "t", "y_ref", "y", "u", "e", "lambda", "sigma_hat", "zeta_hat",
                              "chi", "s", "b1", "b2", "a1", "a2", "p0", "q0", "R", "flags"})
            QVERIFY2(t.column(QLatin1String(c)) >= 0, c);
        QCOMPARE(t.rows.size(), 401); // 2 s at 200 Hz, k = 0..400
        bool ok = false;
        QCOMPARE(t.number(400, QStringLiteral("t"), &ok), 2.0);
        QVERIFY(ok);
        QVERIFY(QFile::exists(m_runs.filePath(QStringLiteral("export/run.events.csv"))));
        const test::CsvTable exported = test::readCsvFile(path); // with its sidecar
        QCOMPARE(exported.metaPath, m_runs.filePath(QStringLiteral("export/run.meta.json")));
        QCOMPARE(exported.meta.value(QStringLiteral("preset")).toString(),
                 QStringLiteral("sma-setpoint-500g"));

        const int seriesBefore = w->dashboard()->seriesCount();
        QVERIFY2(w->openOverlay(path, &error), qPrintable(error));
        QCOMPARE(w->dashboard()->overlayCount(), 1);
        QVERIFY(w->dashboard()->seriesCount() > seriesBefore + 5);
        w->dashboard()->replot();
        QVERIFY(w->dashboard()->pointsDrawn() > 0);
        // A new run keeps the overlay for comparison.
        const int withOverlay = w->dashboard()->seriesCount();
        startByClick(*w);
        QTRY_VERIFY_WITH_TIMEOUT(w->state() == MainWindow::RunState::Stopped, 10000);
        QCOMPARE(w->dashboard()->overlayCount(), 1);
        QCOMPARE(w->dashboard()->seriesCount(), withOverlay);
        w->dashboard()->replot();
        for (const ui::PlotView *p : w->dashboard()->plots()) // a RIASMC run: every plot drawn
            QVERIFY2(!p->emptyNoteShown(), qPrintable(p->objectName()));
        QVERIFY(!w->openOverlay(m_runs.filePath(QStringLiteral("missing.csv")), &error));
        QVERIFY(error.contains(QLatin1String("missing.csv")));
    }

    void overlayReadsBothCsvLayouts()
    {
        // A run recorded by the command line in either layout overlays the same way.
        auto w = makeWindow(MainWindow::PaceChoice::Fast);
        for (const bool comments : {false, true}) {
            const QString csv = m_runs.filePath(comments ? QStringLiteral("layout-comments.csv")
                                                         : QStringLiteral("layout-plain.csv"));
            QStringList args = {
                "run",   "--preset", "sma-setpoint-500g", "--set", "scenario.duration_s=1",
                "--csv", csv};
            if (comments)
                args << "--csv-comments";
            const test::ProcessResult r = test::runTuner(args);
            QVERIFY2(r.code == 0, qPrintable(r.err));
            QString error;
            QVERIFY2(w->openOverlay(csv, &error), qPrintable(error));
            // One overlaid run by its name in the legends; two by number, with a key above
            // the plots (names side by side were cut short to "y (layout-…" alike).
            const QStringList y = test::legendLabels(w->dashboard()->plots().at(0)->chart());
            auto *key = child<QLabel>(w.get(), "overlayKey");
            QVERIFY(key->isVisible());
            if (!comments) {
                QVERIFY2(y.contains(QStringLiteral("y (layout-plain)")), qPrintable(y.join('|')));
                QVERIFY2(key->text().contains(QLatin1String("layout-plain")),
                         qPrintable(key->text()));
            } else {
                QVERIFY2(y.contains(QStringLiteral("y (1)")) && y.contains(QStringLiteral("y (2)")),
                         qPrintable(y.join('|')));
                QVERIFY2(!y.join('|').contains(QLatin1String("layout")), qPrintable(y.join('|')));
                for (const char *name : {"1", "layout-plain", "2", "layout-comments"})
                    QVERIFY2(key->text().contains(QLatin1String(name)), qPrintable(key->text()));
                QVERIFY(key->toolTip().contains(QLatin1String("2 = layout-comments")));
            }
        }
        QCOMPARE(w->dashboard()->overlayCount(), 2);
        w->dashboard()->clearOverlays();
        QVERIFY(!child<QLabel>(w.get(), "overlayKey")->isVisible());
    }

    void streamToggleSendsTheRunLive()
    {
        QUdpSocket listener;
        QVERIFY(listener.bind(QHostAddress::LocalHost, 0));
        auto w = makeWindow(MainWindow::PaceChoice::Fast);
        w->setDuration(1.0);
        auto *box = child<QCheckBox>(w.get(), "stream");
        QVERIFY(!box->isChecked()); // off unless asked for
        QTest::mouseClick(box, Qt::LeftButton, {}, QPoint(5, box->height() / 2));
        QVERIFY(box->isChecked());
        typeInto(child<QLineEdit>(w.get(), "streamUrl"),
                 QStringLiteral("udp://127.0.0.1:%1").arg(listener.localPort()));
        auto *rate = child<QDoubleSpinBox>(w.get(), "streamRate");
        rate->setFocus();
        rate->selectAll();
        QTest::keyClicks(rate, QStringLiteral("20"));
        QTest::keyClick(rate, Qt::Key_Tab);
        QCOMPARE(rate->value(), 20.0);
        startByClick(*w);
        QVERIFY(!box->isEnabled()); // what streams is what the screen shows
        QTRY_VERIFY_WITH_TIMEOUT(w->state() == MainWindow::RunState::Stopped, 10000);
        int count = 0;
        double lastT = -1.0;
        while (listener.hasPendingDatagrams() || listener.waitForReadyRead(500)) {
            while (listener.hasPendingDatagrams()) {
                QByteArray d(static_cast<int>(listener.pendingDatagramSize()), '\0');
                listener.readDatagram(d.data(), d.size());
                const QJsonObject o = QJsonDocument::fromJson(d).object();
                QVERIFY(o.contains(QStringLiteral("y")) && o.contains(QStringLiteral("u")));
                const double t = o.value(QStringLiteral("timestamp")).toDouble();
                QVERIFY(t > lastT);
                lastT = t;
                ++count;
            }
        }
        QCOMPARE(count, 21); // 1 s of run time at 20 samples per second: t = 0, 0.05, .., 1
        QVERIFY(!w->findChild<QListWidget *>(QStringLiteral("eventLog"))
                     ->findItems(QStringLiteral("live stream: 21 samples sent, 0 dropped"),
                                 Qt::MatchExactly)
                     .isEmpty());
        QVERIFY(box->isEnabled());
    }

    void presetSaveAndLoadRoundTrip()
    {
        auto w = makeWindow(MainWindow::PaceChoice::Fast);
        // No run: Apply keeps the edited values for the next start and the saved preset.
        typeInto(child<QLineEdit>(w.get(), "epsilon"), QStringLiteral("0.45"));
        QTest::mouseClick(child<QPushButton>(w.get(), "applyParams"), Qt::LeftButton);
        QCOMPARE(w->paramEditor()->applied().epsilon, 0.45);
        const QString path = m_runs.filePath(QStringLiteral("my-preset.json"));
        QString error;
        QVERIFY2(w->savePresetFile(path, &error), qPrintable(error));
        auto other = makeWindow(MainWindow::PaceChoice::Fast);
        QCOMPARE(other->paramEditor()->applied().epsilon, 0.3);
        QVERIFY2(other->loadPresetFile(path, &error), qPrintable(error));
        QCOMPARE(other->paramEditor()->applied().epsilon, 0.45);
        QCOMPARE(child<QLineEdit>(other.get(), "epsilon")->text(), QStringLiteral("0.45"));
        QVERIFY(!other->loadPresetFile(m_runs.filePath(QStringLiteral("none.json")), &error));
        QVERIFY(error.contains(QLatin1String("none.json")));
    }

    void aBadPresetIsSaidNotSilentlyReplaced()
    {
        // The last preset no longer loads: the window says so (it used to load the default
        // without a word).
        const QString bad = m_runs.filePath(QStringLiteral("gone-bad.json"));
        {
            QFile f(bad);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write(R"({"name": "gone-bad", "controller": {"epsilon": 9}})");
        }
        QSettings().setValue(QStringLiteral("preset/last"), bad);
        {
            MainWindow w;
            QCOMPARE(w.presetName(), QStringLiteral("sma-setpoint-500g"));
            QVERIFY2(w.lastMessage().contains(QLatin1String("gone-bad.json")) &&
                         w.lastMessage().contains(QLatin1String("controller.epsilon")) &&
                         w.lastMessage().contains(QLatin1String("sma-setpoint-500g is loaded")),
                     qPrintable(w.lastMessage()));
            QVERIFY(child<QLabel>(&w, "runMessage")->text().contains(QLatin1String("gone-bad")));
        }
        QSettings().remove(QStringLiteral("preset/last"));
        // A preset file that went bad after it was loaded, chosen again in the box: refused
        // with the reason, and the box shows the preset that is loaded.
        auto w = makeWindow(MainWindow::PaceChoice::Fast);
        const QString file = m_runs.filePath(QStringLiteral("was-good.json"));
        QString error;
        QVERIFY2(w->savePresetFile(file, &error), qPrintable(error));
        QVERIFY2(w->loadPresetFile(file, &error), qPrintable(error));
        QVERIFY(w->selectPreset(QStringLiteral("sma-setpoint-500g"), &error));
        {
            QFile f(file);
            QVERIFY(f.open(QIODevice::WriteOnly | QIODevice::Truncate));
            f.write("{not json");
        }
        auto *box = child<QComboBox>(w.get(), "preset");
        QVERIFY(test::pickItem(box, file));
        QCOMPARE(w->presetName(), QStringLiteral("sma-setpoint-500g"));
        QCOMPARE(box->currentData().toString(), QStringLiteral("sma-setpoint-500g"));
        QVERIFY2(w->lastMessage().contains(QLatin1String("was-good.json")),
                 qPrintable(w->lastMessage()));
    }

    void devicePanelConnectAndDisconnect()
    {
        auto w = makeWindow(MainWindow::PaceChoice::TenTimes);
        auto *backend = child<QComboBox>(w.get(), "deviceBackend");
        QVERIFY(backend->findData(QStringLiteral("sim")) >= 0);
        // The simulated plant: a form from its schema, no JSON line.
        QVERIFY(!w->findChild<QLineEdit *>(QStringLiteral("device_plant_json")));
        QVERIFY(w->findChild<QComboBox *>(QStringLiteral("plant_type")));
        QTest::mouseClick(child<QPushButton>(w.get(), "deviceConnect"), Qt::LeftButton);
        QCOMPARE(w->state(), MainWindow::RunState::Connected);
        QVERIFY(child<QLabel>(w.get(), "deviceState")
                    ->text()
                    .contains(QLatin1String("inactive"), Qt::CaseInsensitive));
        QVERIFY(!backend->isEnabled()); // the form is locked while connected
        const QString csv = w->runCsvPath();
        QTest::mouseClick(child<QPushButton>(w.get(), "deviceDisconnect"), Qt::LeftButton);
        QCOMPARE(w->state(), MainWindow::RunState::Idle);
        QVERIFY(!QFile::exists(csv)); // nothing was recorded: no empty file left
        QVERIFY(backend->isEnabled());
        // A value outside the field's range is not taken: the field keeps the last valid text
        // ("5" of "50", the load's range ends at 20 kg), and that is what the run would use.
        auto *load = child<QDoubleSpinBox>(w.get(), "plant_load_kg");
        load->setFocus();
        QTest::keyClick(load, Qt::Key_A, Qt::ControlModifier);
        QTest::keyClicks(load, QStringLiteral("50"));
        QTest::keyClick(load, Qt::Key_Tab);
        QCOMPARE(load->value(), 5.0);
        QCOMPARE(load->text(), QStringLiteral("5 kg"));
        QCOMPARE(w->effectivePreset()
                     .value(QLatin1String("plant"))
                     .toObject()
                     .value(QLatin1String("load_kg"))
                     .toDouble(),
                 5.0);
    }

    void deviceErrorShowsMessageAndStopsSafely()
    {
        auto w = makeWindow(MainWindow::PaceChoice::TenTimes);
        auto *backend = child<QComboBox>(w.get(), "deviceBackend");
        const int fake = backend->findData(QStringLiteral("fake"));
        QVERIFY2(fake >= 0, "the fake device plugin was not found");
        backend->setCurrentIndex(fake);
        auto *failAt = child<QSpinBox>(w.get(), "device_fail_at");
        failAt->setFocus();
        QTest::keyClick(failAt, Qt::Key_A, Qt::ControlModifier);
        QTest::keyClicks(failAt, QStringLiteral("500"));
        QCOMPARE(failAt->value(), 500);
        // An empty log says what it will list; the first event replaces that note.
        QVERIFY(!child<QLabel>(w.get(), "eventLogEmpty")->isHidden());
        startByClick(*w);
        // A device is paced by its own clock: the window's 10x choice is not applied to it.
        auto *log = child<QListWidget>(w.get(), "eventLog");
        QVERIFY(child<QLabel>(w.get(), "eventLogEmpty")->isHidden());
        QVERIFY(!log->findItems(QStringLiteral("pacing: device fake runs in real time"),
                                Qt::MatchStartsWith)
                     .isEmpty());
        QTRY_VERIFY_WITH_TIMEOUT(w->state() == MainWindow::RunState::Fault, 20000);
        QVERIFY2(w->lastMessage().contains(QLatin1String("link lost")),
                 qPrintable(w->lastMessage()));
        QVERIFY(w->lastMessage().contains(QLatin1String("record so far is kept")));
        QVERIFY(child<QLabel>(w.get(), "runMessage")->text().contains(QLatin1String("link lost")));
        QVERIFY(!child<QLabel>(w.get(), "deviceError")->text().isEmpty());
        QVERIFY(child<QLabel>(w.get(), "runState")->text().contains(QLatin1String("FAULT")));
        // Safe and stopped: nothing runs, Start is available again, the record is kept.
        QVERIFY(child<QPushButton>(w.get(), "start")->isEnabled());
        QVERIFY(!child<QPushButton>(w.get(), "stop")->isEnabled());
        const test::CsvTable t = test::readCsvFile(w->runCsvPath());
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QVERIFY(t.rows.size() >= 400);
        const QString lastFlags = t.rows.last()[t.column(QStringLiteral("flags"))];
        QVERIFY2(lastFlags.contains(QLatin1String("safe_output")) ||
                     lastFlags.contains(QLatin1String("device_error")),
                 qPrintable(lastFlags));
    }
    void hardwareBackendsListedWithTheirSettingsForms()
    {
        auto w = makeWindow(MainWindow::PaceChoice::TenTimes);
        auto *backend = child<QComboBox>(w.get(), "deviceBackend");
        const int ec = backend->findData(QStringLiteral("ethercat"));
        QVERIFY2(ec >= 0, "the EtherCAT plugin is not in the device list");
        backend->setCurrentIndex(ec);
        // The form is the backend's schema: every setting has its field, with its default.
        for (const char *key : {"device_transport", "device_host", "device_port",
                                "device_interface", "device_cycle_period", "device_terminals",
                                "device_vi_gain", "device_pot_gain", "device_lost_frame_limit"})
            QVERIFY2(w->findChild<QWidget *>(QLatin1String(key)), key);
        QVERIFY(!w->findChild<QWidget *>(QStringLiteral("device_plant_json"))); // sim's is gone
        QCOMPARE(child<QLineEdit>(w.get(), "device_host")->text(), QStringLiteral("127.0.0.1"));
        const int serial = backend->findData(QStringLiteral("serial"));
        QVERIFY2(serial >= 0, "the serial plugin is not in the device list");
        backend->setCurrentIndex(serial);
        for (const char *key :
             {"device_port", "device_baud", "device_watchdog_ms", "device_rate_hz"})
            QVERIFY2(w->findChild<QWidget *>(QLatin1String(key)), key);
        QVERIFY(!w->findChild<QWidget *>(QStringLiteral("device_cycle_period")));
    }

    void serialHangUpShowsMessageThenReconnects()
    {
        auto startSim = [](test::SimulatorProcess &sim, const QStringList &options) {
            const QString line = sim.start(QStringLiteral(RIASMC_BIN_DIR "/riasmc-serial-sim"),
                                           QStringList{"--plant", "sma"} + options, "PTY ");
            return line.isEmpty() ? QString() : line.mid(4).trimmed();
        };
        auto w = makeWindow(MainWindow::PaceChoice::RealTime);
        auto *backend = child<QComboBox>(w.get(), "deviceBackend");
        backend->setCurrentIndex(backend->findData(QStringLiteral("serial")));
        // Waits for conditions, not for wall-clock times: a loaded lab PC is normal. The run
        // must stream `count` samples more while it stays RUNNING (a fault fails at once).
        auto streams = [&](long count) {
            const long target = w->samplesSeen() + count;
            QElapsedTimer clock;
            clock.start();
            while (w->state() == MainWindow::RunState::Running && w->samplesSeen() < target &&
                   clock.elapsed() < 30000)
                QTest::qWait(20);
            return w->state() == MainWindow::RunState::Running && w->samplesSeen() >= target;
        };
        // The pty's kernel worker runs at normal priority: on a loaded machine it can hold
        // frames longer than the default 100 ms watchdog. This test is about the hang-up and
        // the reconnect, so it gives the link 1 s (typed, as a user would).
        auto *watchdog = child<QSpinBox>(w.get(), "device_watchdog_ms");
        watchdog->setFocus();
        QTest::keyClick(watchdog, Qt::Key_A, Qt::ControlModifier);
        QTest::keyClicks(watchdog, QStringLiteral("1000"));
        QTest::keyClick(watchdog, Qt::Key_Tab);
        QCOMPARE(watchdog->value(), 1000);
        test::SimulatorProcess sim;
        const QString port = startSim(sim, {});
        QVERIFY2(!port.isEmpty(), qPrintable(sim.output()));
        typeInto(child<QComboBox>(w.get(), "device_port")->lineEdit(), port);
        startByClick(*w);
        QVERIFY2(streams(200), qPrintable(w->lastMessage()));
        // The cable is pulled (the simulator goes, and its pty with it): a visible message,
        // the FAULT state, outputs safe, the record kept.
        sim.stop();
        QTRY_VERIFY_WITH_TIMEOUT(w->state() == MainWindow::RunState::Fault, 10000);
        QVERIFY2(w->lastMessage().contains(QLatin1String("hung up")), qPrintable(w->lastMessage()));
        QVERIFY(child<QLabel>(w.get(), "runMessage")->text().contains(QLatin1String("hung up")));
        QVERIFY(child<QLabel>(w.get(), "runState")->text().contains(QLatin1String("FAULT")));
        const test::CsvTable t = test::readCsvFile(w->runCsvPath());
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QVERIFY(t.rows.size() > 100);
        QVERIFY(t.rows.last()[t.column(QStringLiteral("flags"))].contains(
            QLatin1String("safe_output")));
        QCOMPARE(t.number(t.rows.size() - 1, QStringLiteral("u")), 0.0);
        // Plugged back in (a new simulator, a new pty): Start again, without a restart.
        test::SimulatorProcess again;
        const QString port2 = startSim(again, {});
        QVERIFY(!port2.isEmpty());
        typeInto(child<QComboBox>(w.get(), "device_port")->lineEdit(), port2);
        startByClick(*w);
        QVERIFY2(streams(200), qPrintable(w->lastMessage()));
        stopAndWait(*w);
    }
};

QTEST_MAIN(TstMainWindow)
#include "tst_main_window.moc"
