// The Health tab (ui/health_panel.h) in the real main window: a click on its tab, a click on
// Start, a real run of the simulated SMA rig, and what the panel's labels and the tab then say.
//   - a constant reference without disturbance: the starving warning with its reason, the
//     tab marked, the variation shown in red;
//   - a set-point preset: figures, no warning, the fixed-weights mode named;
//   - a baseline (PID): nothing to watch, said so.
#include "tests/common/gui_fixture.h"
#include "ui/health_panel.h"
#include "ui/main_window.h"

#include <QFile>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QPushButton>
#include <QTabBar>
#include <QTabWidget>
#include <QTemporaryDir>
#include <QtTest>

using namespace riasmc;
using riasmc::test::child;
using riasmc::ui::MainWindow;

class TstHealthView : public QObject
{
    Q_OBJECT

    QTemporaryDir m_runs;

    std::unique_ptr<MainWindow> window(const QString &preset)
    {
        test::WindowSetup setup;
        setup.preset = preset;
        setup.pace = MainWindow::PaceChoice::Fast;
        return test::makeMainWindow(m_runs.path(), setup);
    }

    /// Clicks the tab titled "Health" (whatever its mark) and returns the tab widget.
    static QTabWidget *showHealthTab(MainWindow &w)
    {
        auto *tabs = child<QTabWidget>(&w, "sideTabs");
        auto *panel = child<QWidget>(&w, "healthPanel");
        const int index = tabs->indexOf(panel);
        if (index < 0)
            qFatal("no Health tab");
        QTabBar *bar = tabs->tabBar();
        QTest::mouseClick(bar, Qt::LeftButton, {}, bar->tabRect(index).center());
        if (tabs->currentIndex() != index)
            qFatal("the click did not show the Health tab");
        return tabs;
    }

    static void runToTheEnd(MainWindow &w)
    {
        QTest::mouseClick(child<QPushButton>(&w, "start"), Qt::LeftButton);
        QVERIFY2(w.state() == MainWindow::RunState::Running, qPrintable(w.lastMessage()));
        QTRY_VERIFY_WITH_TIMEOUT(w.state() == MainWindow::RunState::Stopped, 60000);
        QTest::qWait(100); // a frame: the labels refreshed
    }

    static QString label(MainWindow &w, const char *name)
    {
        return child<QLabel>(&w, name)->text();
    }

private slots:
    void constantReferenceWarnsStarved()
    {
        // The regulation preset without its load steps: 5 mm and nothing else for 20 s.
        QFile in(QStringLiteral(RIASMC_SOURCE_DIR "/resources/presets/sma-load-200g.json"));
        QVERIFY(in.open(QIODevice::ReadOnly));
        QJsonObject preset = QJsonDocument::fromJson(in.readAll()).object();
        QJsonObject plant = preset.value("plant").toObject();
        plant.remove("load_events");
        preset.insert("plant", plant);
        QJsonObject scenario = preset.value("scenario").toObject();
        scenario.insert("duration_s", 20);
        preset.insert("scenario", scenario);
        preset.insert("name", "sma-constant");
        QTemporaryDir dir;
        const QString path = dir.filePath("sma-constant.json");
        QFile out(path);
        QVERIFY(out.open(QIODevice::WriteOnly));
        out.write(QJsonDocument(preset).toJson());
        out.close();

        auto w = window(path);
        QTabWidget *tabs = showHealthTab(*w);
        QCOMPARE(label(*w, "healthStatus"), QString("Health: not computed for this run."));
        runToTheEnd(*w);
        const QString warnings = label(*w, "healthWarnings");
        QVERIFY2(warnings.contains("starved: no excitation for 8 s") &&
                     warnings.contains("at t = "),
                 qPrintable(warnings));
        QVERIFY2(tabs->tabText(tabs->currentIndex()).contains(QChar(0x26A0)),
                 qPrintable(tabs->tabText(tabs->currentIndex())));
        auto *variation = child<QLabel>(w.get(), "healthVariation");
        QVERIFY(variation->text().toDouble() < 5e-6);
        QVERIFY(variation->styleSheet().contains("#c62828")); // red: below its limit
        QVERIFY(label(*w, "healthStatus").startsWith("Health at t = "));
    }

    void setpointRunIsHealthy()
    {
        auto w = window(QStringLiteral("sma-setpoint-500g"));
        w->setDuration(20.0);
        QTabWidget *tabs = showHealthTab(*w);
        runToTheEnd(*w);
        QCOMPARE(label(*w, "healthWarnings"), QString("No warning."));
        QCOMPARE(tabs->tabText(tabs->currentIndex()), QString("Health"));
        QVERIFY2(label(*w, "healthUpdate").endsWith(" %"), qPrintable(label(*w, "healthUpdate")));
        QVERIFY(label(*w, "healthVariation").toDouble() > 0.0);
        QVERIFY2(label(*w, "healthRcond").contains("fixed weights"),
                 qPrintable(label(*w, "healthRcond")));
        QVERIFY(label(*w, "healthSigma").endsWith("mm/s")); // y shown in mm
    }

    void baselineHasNothingToWatch()
    {
        auto w = window(QStringLiteral("tuned-pid"));
        w->setDuration(5.0);
        showHealthTab(*w);
        runToTheEnd(*w);
        QVERIFY2(label(*w, "healthStatus").contains("no estimator"),
                 qPrintable(label(*w, "healthStatus")));
        QVERIFY(label(*w, "healthWarnings").isEmpty());
    }
};

QTEST_MAIN(TstHealthView)
#include "tst_health_view.moc"
