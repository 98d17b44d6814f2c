// The Tuning tab, driven as a user would: real mouse clicks and keys on the
// main window's widgets (offscreen), a real search of the tuner (app/tune.h) on the simulated
// SMA rig on its worker thread, a click on a point of the Pareto scatter, Load into editor,
// Apply, Undo; a search refused beside a hardware device; Esc E-STOPs a run while a search
// runs.
#include "app/engine/engine.h"
#include "app/run_session.h"
#include "app/tune.h"
#include "tests/common/gui_fixture.h"
#include "ui/apply_history.h"
#include "ui/dashboard.h"
#include "ui/main_window.h"
#include "ui/param_editor.h"
#include "ui/tuning_panel.h"

#include <QChart>
#include <QChartView>
#include <QComboBox>
#include <QDir>
#include <QFile>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QLogValueAxis>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QProgressBar>
#include <QPushButton>
#include <QRegularExpression>
#include <QScatterSeries>
#include <QScrollArea>
#include <QSpinBox>
#include <QSplitter>
#include <QStandardPaths>
#include <QTabBar>
#include <QTabWidget>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QToolButton>
#include <QValueAxis>
#include <QtTest>

using namespace riasmc;
using riasmc::test::child;
using riasmc::test::clickAt;
using riasmc::ui::MainWindow;
using riasmc::ui::TuningPanel;

class TstTuningPanel : public QObject
{
    Q_OBJECT

    QTemporaryDir m_runs;

    std::unique_ptr<MainWindow> makeWindow()
    {
        return test::makeMainWindow(m_runs.path(),
                                    {QStringLiteral("sma-load-200g"),
                                     MainWindow::PaceChoice::TenTimes, 600.0, QSize(1400, 900)});
    }

    /// Shows the Tuning tab by clicking its tab, and a widget of it (scrolled into view).
    static void showTuningTab(MainWindow &w)
    {
        auto *tabs = child<QTabWidget>(&w, "sideTabs");
        const int index = tabs->indexOf(w.tuningPanel());
        QVERIFY(index >= 0);
        QTabBar *bar = tabs->tabBar();
        clickAt(bar, bar->tabRect(index).center());
        QCOMPARE(tabs->currentIndex(), index);
    }

    /// The window's parts a layout test looks at, and what the side panel and the plots had
    /// on the Parameters tab before the Tuning tab was shown.
    struct Layout
    {
        QSplitter *splitter = nullptr;
        QTabWidget *tabs = nullptr;
        TuningPanel *panel = nullptr;
        QWidget *plots = nullptr;
        int sideBefore = 0;
        int plotsOnParameters = 0;
    };
    /// Resizes the window on the Parameters tab, notes the widths, then shows the Tuning tab.
    static void showTuningTabAt(MainWindow &w, QSize size, Layout &l)
    {
        l.splitter = child<QSplitter>(&w, "mainSplitter");
        l.tabs = child<QTabWidget>(&w, "sideTabs");
        l.panel = w.tuningPanel();
        l.plots = w.dashboard();
        clickAt(l.tabs->tabBar(), l.tabs->tabBar()->tabRect(0).center()); // Parameters
        w.resize(size);
        QTRY_COMPARE(w.size(), size);
        QCoreApplication::processEvents();
        l.sideBefore = l.splitter->sizes().value(1);
        l.plotsOnParameters = l.plots->width();
        showTuningTab(w);
        QCoreApplication::processEvents();
    }

    /// Clicks the tab of a page of the Tuning tab (its panes shown as pages, a narrow panel).
    static void clickPage(QWidget *window, TuningPanel::Page page)
    {
        auto *bar = child<QTabBar>(window, "tunePages");
        QVERIFY(bar->isVisible());
        clickAt(bar, bar->tabRect(page == TuningPanel::Page::Results ? 1 : 0).center());
        QCOMPARE(qobject_cast<TuningPanel *>(bar->parentWidget())->page(), page);
    }

    /// Why c is not shown whole (empty: it is): hidden, outside the window or cut by a parent
    /// (a scroll area's viewport, a splitter).
    static QString notWhole(QWidget *c)
    {
        QWidget *window = c->window();
        if (!c->isVisible())
            return c->objectName() + QStringLiteral(" hidden");
        if (!window->rect().contains(QRect(c->mapTo(window, QPoint(0, 0)), c->size())))
            return c->objectName() + QStringLiteral(" outside the window");
        for (QWidget *a = c->parentWidget(); a && a != window; a = a->parentWidget())
            if (!a->rect().contains(QRect(c->mapTo(a, QPoint(0, 0)), c->size())))
                return c->objectName() + QStringLiteral(" cut by a ") +
                       a->metaObject()->className();
        return QString();
    }

    static QRect inWindow(QWidget *c)
    {
        return QRect(c->mapTo(c->window(), QPoint(0, 0)), c->size());
    }

    static void scrollTo(QWidget *widget)
    {
        QCoreApplication::processEvents(); // pending layouts first: the geometry scrolled to
        // The Tuning tab's panes as pages: the widget's page first, by its tab.
        for (QWidget *p = widget->parentWidget(); p; p = p->parentWidget())
            if (auto *panel = qobject_cast<TuningPanel *>(p)) {
                if (!panel->stacked())
                    break;
                auto *settings = child<QWidget>(panel, "tuneSettingsArea");
                auto *results = child<QWidget>(panel, "tuneResults");
                if (settings->isAncestorOf(widget) && panel->page() != TuningPanel::Page::Search)
                    clickPage(panel->window(), TuningPanel::Page::Search);
                if (results->isAncestorOf(widget) && panel->page() != TuningPanel::Page::Results)
                    clickPage(panel->window(), TuningPanel::Page::Results);
                QCoreApplication::processEvents();
                break;
            }
        for (QWidget *p = widget->parentWidget(); p; p = p->parentWidget())
            if (auto *area = qobject_cast<QScrollArea *>(p)) {
                area->ensureWidgetVisible(widget, 10, 10);
                break;
            }
        QCoreApplication::processEvents();
    }

    static void clickButton(MainWindow &w, const char *name)
    {
        auto *b = child<QAbstractButton>(&w, name);
        scrollTo(b);
        QVERIFY2(b->isEnabled(), name);
        clickAt(b);
    }

    /// A small real search: one scenario, one variation, a Latin hypercube of 12 points. With
    /// the panes as pages, Start (above both) shows the Results page.
    static void runSmallSearch(MainWindow &w)
    {
        TuningPanel *panel = w.tuningPanel();
        showTuningTab(w);
        panel->setScenarios({QStringLiteral("sma-load-200g")});
        panel->setMethod(QStringLiteral("lhs"));
        auto *budget = child<QSpinBox>(&w, "tuneBudget");
        scrollTo(budget);
        budget->setFocus();
        QTest::keyClick(budget, Qt::Key_A, Qt::ControlModifier);
        QTest::keyClicks(budget, QStringLiteral("12"));
        QTest::keyClick(budget, Qt::Key_Tab);
        QCOMPARE(budget->value(), 12);
        panel->setVariations(1);
        QSignalSpy finished(panel, &TuningPanel::searchFinished);
        if (panel->stacked()) {
            QCOMPARE(panel->page(), TuningPanel::Page::Search);
            QVERIFY(!panel->chartView()->isVisible());
        }
        clickButton(w, "tuneStart");
        if (panel->stacked()) {
            QCOMPARE(panel->page(), TuningPanel::Page::Results);
            QVERIFY2(notWhole(panel->chartView()).isEmpty(),
                     qPrintable(notWhole(panel->chartView())));
        }
        QVERIFY2(panel->searching() || finished.count() == 1, qPrintable(panel->statusText()));
        QVERIFY(!child<QPushButton>(&w, "tuneStart")->isEnabled() || finished.count() == 1);
        QTRY_VERIFY_WITH_TIMEOUT(finished.count() == 1, 240000);
    }

private slots:
    void initTestCase()
    {
        test::initTestApp("tst_tuning_panel", FAKE_PLUGIN_DIR);
        QVERIFY(m_runs.isValid());
    }

    // Start runs the tuner's own search on a worker; the progress, the scatter and the pick
    // come from its rows; a click on a point shows its parameters and overlays its run.
    void searchFillsTheScatterAndAClickOverlaysARun()
    {
        auto w = makeWindow();
        TuningPanel *panel = w->tuningPanel();
        runSmallSearch(*w);
        const std::vector<app::TuneRow> &rows = panel->rows();
        QCOMPARE(int(rows.size()), 12);
        QCOMPARE(child<QProgressBar>(w.get(), "tuneProgress")->value(), 12);
        QVERIFY2(panel->statusText().startsWith(QLatin1String("Done: 12 evaluations")),
                 qPrintable(panel->statusText()));
        int feasible = 0;
        for (const app::TuneRow &r : rows)
            feasible += r.feasible;
        QVERIFY2(feasible > 0, "no feasible point in a small search of the SMA rig");
        QCOMPARE(panel->pointSeries()->count(), feasible);
        // The pick is selected at the end, and its run overlaid on the plots.
        const int pick = app::pickRow(rows, QStringLiteral("knee"));
        QCOMPARE(panel->selectedRow(), pick);
        // Named by its id, as the CLI's report and evaluations.csv name it (it said one more).
        QVERIFY2(panel->statusText().contains(
                     QStringLiteral("evaluation %1,").arg(rows[std::size_t(pick)].id)),
                 qPrintable(panel->statusText()));
        QTRY_VERIFY_WITH_TIMEOUT(panel->overlaysLoaded() == 1, 60000);
        QCOMPARE(w->dashboard()->overlayCount(), 1);
        {
            // Selected, the pick keeps its colour: a ring marks the selection (a filled red
            // disc over the green square drew a brown blot that was neither).
            QChartView *view = panel->chartView();
            scrollTo(view);
            const app::TuneRow &p = rows[std::size_t(pick)];
            const QPoint at = view->mapFromScene(view->chart()->mapToPosition(
                QPointF(p.accuracy, p.smoothness), panel->pointSeries()));
            const QColor c = view->grab().toImage().pixelColor(at);
            QVERIFY2(c.green() > c.red() + 60 && c.green() > c.blue() + 60,
                     qPrintable(QStringLiteral("pick drawn as %1").arg(c.name())));
        }

        {
            // The axes are labelled at values a reader can use: RMSE ticks at a round step
            // (1, 2 or 5 times a power of ten, from a multiple of it; they were 0.28, 2.84,
            // 5.40 ..), and TV(u) at two powers of the log axis' base at least (one "1" alone
            // before).
            const auto axes = panel->chartView()->chart()->axes();
            auto *ax = qobject_cast<QValueAxis *>(axes.value(0));
            auto *ay = qobject_cast<QLogValueAxis *>(axes.value(1));
            QVERIFY(ax && ay);
            const double step = (ax->max() - ax->min()) / (ax->tickCount() - 1);
            const double mant = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
            QVERIFY2(std::abs(mant - 1) < 1e-6 || std::abs(mant - 2) < 1e-6 ||
                         std::abs(mant - 5) < 1e-6,
                     qPrintable(QStringLiteral("RMSE ticks %1 .. %2 by %3")
                                    .arg(ax->min())
                                    .arg(ax->max())
                                    .arg(step)));
            const double k = ax->min() / step;
            QVERIFY2(std::abs(k - std::round(k)) < 1e-6, qPrintable(QString::number(ax->min())));
            // Every point in the range, but an outlier past it: counted in the axis title.
            int beyond = 0;
            for (const QPointF &pt : panel->pointSeries()->points()) {
                QVERIFY(pt.x() >= ax->min());
                beyond += pt.x() > ax->max();
            }
            QVERIFY2(beyond == 0 ||
                         ax->titleText().contains(QStringLiteral("(%1 more").arg(beyond)),
                     qPrintable(ax->titleText()));
            int powers = 0;
            for (int e = -40; e <= 40; ++e) {
                const double v = std::pow(ay->base(), e);
                powers += v >= ay->min() && v <= ay->max();
            }
            QVERIFY2(powers >= 2, qPrintable(QStringLiteral("TV(u) %1 .. %2, base %3")
                                                 .arg(ay->min())
                                                 .arg(ay->max())
                                                 .arg(ay->base())));
        }

        // Click another feasible point of the scatter, where the chart draws it.
        int other = -1;
        for (int i = 0; i < int(rows.size()); ++i)
            if (rows[std::size_t(i)].feasible && i != pick) {
                other = i;
                break;
            }
        if (other < 0)
            QSKIP("only one feasible point");
        QChartView *view = panel->chartView();
        scrollTo(view);
        const app::TuneRow &r = rows[std::size_t(other)];
        const QPointF scene =
            view->chart()->mapToPosition(QPointF(r.accuracy, r.smoothness), panel->pointSeries());
        const QPoint at = view->mapFromScene(scene);
        QVERIFY(view->viewport()->rect().contains(at));
        QTest::mouseClick(view->viewport(), Qt::LeftButton, {}, at);
        QCoreApplication::processEvents();
        // Points may sit on top of each other: the one selected is at the click.
        QVERIFY(panel->selectedRow() >= 0);
        qInfo("%d feasible of %d; pick %d, clicked %d, selected %d", feasible, int(rows.size()),
              pick, other, panel->selectedRow());
        const app::TuneRow &chosen = rows[std::size_t(panel->selectedRow())];
        QVERIFY(std::abs(std::log(chosen.accuracy / r.accuracy)) < 0.05);
        QVERIFY2(panel->detailsText().contains(QStringLiteral("Evaluation %1").arg(chosen.id)),
                 qPrintable(panel->detailsText()));
        QVERIFY(panel->detailsText().contains(QLatin1String("epsilon")));
        QVERIFY(panel->detailsText().contains(QLatin1String("sma-load-200g: RMSE")));
        // In the units the dashboard shows (mm and A/s), not the metres the tuner scores in.
        const QRegularExpression units(
            QStringLiteral("RMSE ([0-9.e+-]+) mm, TV\\(u\\) [0-9.e+-]+ A/s"));
        const QRegularExpressionMatch m = units.match(panel->detailsText());
        QVERIFY2(m.hasMatch(), qPrintable(panel->detailsText()));
        const double rmseMm = m.captured(1).toDouble();
        QVERIFY2(rmseMm > 0.01 && rmseMm < 100.0, qPrintable(m.captured(1)));
        if (panel->selectedRow() != pick) {
            QTRY_VERIFY_WITH_TIMEOUT(panel->overlaysLoaded() == 2, 60000);
            QCOMPARE(w->dashboard()->overlayCount(), 2);
            // Two overlaid runs: numbered in the legends, named in the key above the plots.
            const QStringList y = test::legendLabels(w->dashboard()->plots().at(0)->chart());
            QVERIFY2(y.contains(QStringLiteral("y (1)")) && y.contains(QStringLiteral("y (2)")),
                     qPrintable(y.join('|')));
            const QString key = child<QLabel>(w.get(), "overlayKey")->toolTip();
            QVERIFY2(
                key.contains(QStringLiteral("1 = tuned #%1").arg(rows[std::size_t(pick)].id)) &&
                    key.contains(QStringLiteral("2 = tuned #%1").arg(chosen.id)),
                qPrintable(key));
        }
    }

    // Load into editor fills the fields, applies nothing; Apply applies it and the history
    // records it; Undo puts the previous set back into the editor, Apply applies that.
    void loadIntoEditorApplyAndUndo()
    {
        auto w = makeWindow();
        TuningPanel *panel = w->tuningPanel();
        runSmallSearch(*w);
        const int pick = panel->selectedRow();
        QVERIFY(pick >= 0);
        const ParamValues before = w->paramEditor()->appliedValues();
        clickButton(*w, "tuneLoad");
        // Nothing applied yet: the set waits in the editor, in the Parameters tab.
        QVERIFY2(child<QTabWidget>(w.get(), "sideTabs")->currentIndex() == 0,
                 qPrintable(panel->statusText()));
        QVERIFY(w->paramEditor()->appliedValues() == before);
        QVERIFY(w->paramEditor()->canApply());
        const QJsonObject tuned = panel->rows()[std::size_t(pick)].params;
        const double epsilon = tuned.value(QLatin1String("epsilon")).toDouble();
        QVERIFY(
            std::abs(w->paramEditor()->editedValues()->number(riasmcParamTable().find("epsilon")) -
                     epsilon) <= 1e-12 * epsilon);
        QVERIFY(w->modifications().isEmpty() ||
                !w->modifications().join(QLatin1Char(' ')).contains(QLatin1String("epsilon")));

        clickButton(*w, "applyParams");
        QVERIFY(std::abs(w->paramEditor()->applied().epsilon - epsilon) <= 1e-12 * epsilon);
        ui::ApplyHistory *history = panel->history();
        QCOMPARE(history->count(), 2); // the set before, and the tuned one
        QVERIFY2(history->text(1).contains(QLatin1String("tuned evaluation")),
                 qPrintable(history->text(1)));
        QCOMPARE(history->current(), 1);

        // Undo: the set before goes into the editor; Apply applies it.
        showTuningTab(*w);
        clickButton(*w, "applyHistoryUndo");
        QVERIFY(w->paramEditor()->canApply());
        QVERIFY(std::abs(w->paramEditor()->applied().epsilon - epsilon) <=
                1e-12 * epsilon); // not applied by Undo itself
        clickButton(*w, "applyParams");
        QVERIFY(w->paramEditor()->appliedValues() == before);
        QCOMPARE(history->count(), 3);
        QVERIFY2(history->text(2).contains(QLatin1String("undo")), qPrintable(history->text(2)));
        QCOMPARE(history->current(), 0);
        QVERIFY(!history->canUndo());
        qInfo("history: %s | %s | %s", qPrintable(history->text(0)), qPrintable(history->text(1)),
              qPrintable(history->text(2)));
    }

    // No search beside a connected hardware device.
    // With a baseline controller chosen, the Parameters tab shows that controller's form: a
    // loaded RIASMC set waits in the RIASMC's (hidden) form, and the Tuning tab stays, saying
    // what to do. Choosing the RIASMC shows the set, not applied.
    void loadIntoEditorWithABaselineControllerSaysWhatToDo()
    {
        auto w = makeWindow();
        TuningPanel *panel = w->tuningPanel();
        runSmallSearch(*w);
        const int pick = panel->selectedRow();
        QVERIFY(pick >= 0);
        auto *type = child<QComboBox>(w.get(), "controllerType");
        QVERIFY(test::pickItem(type, QStringLiteral("pid")));
        showTuningTab(*w);
        auto *tabs = child<QTabWidget>(w.get(), "sideTabs");
        const int tuningTab = tabs->currentIndex();
        QVERIFY(tuningTab != 0);
        clickButton(*w, "tuneLoad");
        QCOMPARE(tabs->currentIndex(), tuningTab);
        QVERIFY2(panel->statusText().contains(QLatin1String("choose RIASMC")),
                 qPrintable(panel->statusText()));
        QVERIFY(!child<QLineEdit>(w.get(), "epsilon")->isVisible());

        QVERIFY(test::pickItem(type, QStringLiteral("riasmc")));
        tabs->setCurrentIndex(0);
        QVERIFY(child<QLineEdit>(w.get(), "epsilon")->isVisible());
        const double epsilon =
            panel->rows()[std::size_t(pick)].params.value(QLatin1String("epsilon")).toDouble();
        QVERIFY(w->paramEditor()->canApply()); // waiting for Apply
        QVERIFY(
            std::abs(w->paramEditor()->editedValues()->number(riasmcParamTable().find("epsilon")) -
                     epsilon) <= 1e-12 * epsilon);

        // Quit asks, and keeps the tuning results (and the loaded set).
        QTemporaryDir kept;
        qputenv("XDG_DATA_HOME", kept.path().toLocal8Bit());
        const int evaluations = static_cast<int>(panel->rows().size());
        w->activateWindow();
        QVERIFY(QTest::qWaitForWindowActive(w.get()));
        QTest::keyClick(w->windowHandle(), Qt::Key_Q, Qt::ControlModifier);
        QCoreApplication::processEvents();
        QMessageBox *box = nullptr;
        for (QWidget *top : QApplication::topLevelWidgets())
            if (top->isVisible() && top->objectName() == QLatin1String("quitBox"))
                box = qobject_cast<QMessageBox *>(top);
        QVERIFY2(box, "tuning results dropped without a question");
        QVERIFY2(box->text().contains(QStringLiteral("%1 tuning evaluations").arg(evaluations)),
                 qPrintable(box->text()));
        QAbstractButton *quit = nullptr;
        for (QAbstractButton *b : box->buttons())
            if (b->text() == QLatin1String("Quit"))
                quit = b;
        QVERIFY(quit);
        clickAt(quit); // the box deletes itself
        QTRY_VERIFY(!w->isVisible());
        const QStringList dirs =
            QDir(m_runs.path()).entryList({QStringLiteral("tuning-*")}, QDir::Dirs);
        QCOMPARE(dirs.size(), 1);
        QFile csv(QDir(m_runs.path()).filePath(dirs.first() + QStringLiteral("/evaluations.csv")));
        QVERIFY(csv.open(QIODevice::ReadOnly));
        const std::vector<app::TuneRow> back = app::readEvaluations(
            *panel->searchSettings(), QString::fromUtf8(csv.readAll()), csv.fileName());
        QCOMPARE(static_cast<int>(back.size()), evaluations);
        QCOMPARE(back.front().accuracy, panel->rows().front().accuracy);
        qunsetenv("XDG_DATA_HOME");
    }

    void searchRefusedWhileHardwareIsConnected()
    {
        auto w = makeWindow();
        auto *backend = child<QComboBox>(w.get(), "deviceBackend");
        const int fake = backend->findData(QStringLiteral("fake"));
        if (fake < 0)
            QSKIP("the fake device plugin (tests/devices) is not part of this build");
        backend->setCurrentIndex(fake);
        QVERIFY(w->connectDevice());
        QVERIFY(w->session());
        showTuningTab(*w);
        w->tuningPanel()->setScenarios({QStringLiteral("sma-load-200g")});
        clickButton(*w, "tuneStart");
        QVERIFY(!w->tuningPanel()->searching());
        QVERIFY2(w->tuningPanel()->statusText().contains(QLatin1String("hardware device (fake)")),
                 qPrintable(w->tuningPanel()->statusText()));
        w->disconnectDevice();
    }

    // A search that runs stops when a hardware device connects (its loop keeps its cores).
    void searchStopsWhenHardwareConnects()
    {
        auto w = makeWindow();
        TuningPanel *panel = w->tuningPanel();
        auto *backend = child<QComboBox>(w.get(), "deviceBackend");
        const int fake = backend->findData(QStringLiteral("fake"));
        if (fake < 0)
            QSKIP("the fake device plugin (tests/devices) is not part of this build");
        showTuningTab(*w);
        panel->setBudget(400);
        clickButton(*w, "tuneStart");
        QVERIFY2(panel->searching(), qPrintable(panel->statusText()));
        backend->setCurrentIndex(fake);
        QVERIFY(w->connectDevice());
        QTRY_VERIFY_WITH_TIMEOUT(!panel->searching(), 120000);
        QVERIFY2(panel->statusText().contains(QLatin1String("hardware device (fake)")),
                 qPrintable(panel->statusText()));
        w->disconnectDevice();
    }

    // Esc E-STOPs a run at once while a search keeps the other cores busy.
    void eStopIsImmediateDuringASearch()
    {
        auto w = makeWindow();
        TuningPanel *panel = w->tuningPanel();
        showTuningTab(*w);
        panel->setScenarios({QStringLiteral("sma-load-200g"), QStringLiteral("sma-stochastic")});
        panel->setBudget(400);
        clickButton(*w, "tuneStart");
        QVERIFY2(panel->searching(), qPrintable(panel->statusText()));
        clickAt(child<QPushButton>(w.get(), "start"));
        QCOMPARE(w->state(), MainWindow::RunState::Running);
        QTRY_VERIFY_WITH_TIMEOUT(w->samplesSeen() > 20, 20000);
        // Focus in the Tuning tab's budget field, half-typed: Esc still stops.
        auto *budget = child<QSpinBox>(w.get(), "tuneBudget");
        scrollTo(budget);
        budget->setFocus();
        QTest::keyClicks(budget, QStringLiteral("9"));
        QTest::keyClick(QGuiApplication::focusWindow() ? QGuiApplication::focusWindow()
                                                       : w->windowHandle(),
                        Qt::Key_Escape);
        QCoreApplication::processEvents();
        QVERIFY(w->session() && w->session()->engine().eStopLatched());
        // The E-STOP stops the search too, and says so.
        QVERIFY2(w->lastMessage().contains(QLatin1String("tuning search is stopped")),
                 qPrintable(w->lastMessage()));
        QTRY_VERIFY_WITH_TIMEOUT(!panel->searching(), 120000);
        QVERIFY2(panel->statusText().startsWith(QLatin1String("Stopped after")) &&
                     panel->statusText().contains(QLatin1String("E-STOP")),
                 qPrintable(panel->statusText()));
        w->stopRun();
        QTRY_VERIFY_WITH_TIMEOUT(w->state() == MainWindow::RunState::Stopped, 20000);
    }

    // With no run, the E-STOP stops a search and says so (not only "no
    // run is active"); F5 and Shift+F5 start and stop a run while a non-modal box has the
    // focus.
    void eStopStopsASearchAndF5WorksFromABox()
    {
        auto w = makeWindow();
        TuningPanel *panel = w->tuningPanel();
        showTuningTab(*w);
        panel->setScenarios({QStringLiteral("sma-load-200g")});
        panel->setBudget(400);
        clickButton(*w, "tuneStart");
        QVERIFY2(panel->searching(), qPrintable(panel->statusText()));
        QTest::keyClick(w->windowHandle(), Qt::Key_Escape);
        QCoreApplication::processEvents();
        QVERIFY2(w->lastMessage().contains(QLatin1String("tuning search is stopped")),
                 qPrintable(w->lastMessage()));
        QTRY_VERIFY_WITH_TIMEOUT(!panel->searching(), 120000);
        QVERIFY2(panel->statusText().contains(QLatin1String("E-STOP")),
                 qPrintable(panel->statusText()));
        QVERIFY(panel->rows().size() < 400);
        // Help > Shortcuts: a non-modal note, active, with the focus.
        QMenu *help = nullptr;
        for (QAction *a : w->menuBar()->actions())
            if (a->text() == QLatin1String("&Help"))
                help = a->menu();
        QVERIFY(help);
        help->actions().first()->trigger();
        QWidget *note = nullptr;
        for (QWidget *top : QApplication::topLevelWidgets())
            if (top->isVisible() && top->objectName() == QLatin1String("noteBox"))
                note = top;
        QVERIFY(note);
        note->activateWindow();
        QVERIFY(QTest::qWaitForWindowActive(note));
        // The E-STOP that stopped the search is latched: F5 starts nothing until it is reset.
        QTest::keyClick(note->windowHandle(), Qt::Key_F5);
        QCoreApplication::processEvents();
        QVERIFY(w->state() != MainWindow::RunState::Running);
        w->resetEStop();
        QTest::keyClick(note->windowHandle(), Qt::Key_F5);
        QCoreApplication::processEvents();
        QVERIFY2(w->state() == MainWindow::RunState::Running, qPrintable(w->lastMessage()));
        QTest::keyClick(note->windowHandle(), Qt::Key_F5, Qt::ShiftModifier);
        QCoreApplication::processEvents();
        QTRY_VERIFY_WITH_TIMEOUT(w->state() == MainWindow::RunState::Stopped, 20000);
        note->close();
    }

    // Every scenario of the list is in view (11 rows, not 4 or 5), at the
    // smallest window and at 1600x1000.
    void everyScenarioRowInView()
    {
        auto w = makeWindow();
        for (const QSize size : {QSize(1024, 700), QSize(1600, 1000)}) {
            w->resize(size);
            QTRY_COMPARE(w->size(), size);
            showTuningTab(*w);
            auto *list = child<QListWidget>(w.get(), "tuneScenarios");
            scrollTo(list);
            QVERIFY(list->count() >= 8);
            for (int i = 0; i < list->count(); ++i)
                QVERIFY2(list->viewport()->rect().contains(list->visualItemRect(list->item(i))),
                         qPrintable(list->item(i)->text()));
        }
    }

    // The Pareto plot's accuracy axis is not stretched by an outlier (a
    // smooth, inaccurate point at 10): the points near the paper's (1, 1) keep the width.
    void paretoAxisIgnoresAnOutlier()
    {
        std::vector<app::TuneRow> rows;
        for (double a : {0.9, 0.95, 1.0, 1.1, 1.2, 10.0}) {
            app::TuneRow r;
            r.feasible = true;
            r.accuracy = a;
            r.smoothness = 2.0 / a;
            rows.push_back(r);
        }
        int beyond = 0;
        const auto range = ui::paretoAccuracyRange(rows, 1, &beyond);
        QCOMPARE(beyond, 1);
        QCOMPARE(range.first, 0.9);
        QCOMPARE(range.second, 1.2);
        // The pick is always in view, and nothing is left out without an outlier.
        QCOMPARE(ui::paretoAccuracyRange(rows, 5, &beyond).second, 10.0);
        QCOMPARE(beyond, 0);
    }

    // Invalid ranges are refused before anything runs, naming the parameter.
    void badRangeRefused()
    {
        auto w = makeWindow();
        showTuningTab(*w);
        auto *table = child<QTableWidget>(w.get(), "tuneRanges");
        int row = -1;
        for (int i = 0; i < table->rowCount(); ++i)
            if (table->item(i, 0)->text() == QLatin1String("epsilon"))
                row = i;
        QVERIFY(row >= 0);
        table->item(row, 2)->setText(QStringLiteral("5")); // epsilon <= 2 (Lemma 1)
        clickButton(*w, "tuneStart");
        QVERIFY(!w->tuningPanel()->searching());
        QVERIFY2(w->tuningPanel()->statusText().contains(QLatin1String("epsilon")),
                 qPrintable(w->tuningPanel()->statusText()));
    }

    // A wide window (1600x1000): the side panel widens, the plots keeping a width at which
    // nothing of them is cut, and the settings and the results stand side by side: Start,
    // Stop, the progress and the Pareto scatter whole and unscrolled beside the settings.
    // Resized to 1024x700 on the tab, the panes become pages and the plots get their width
    // back; 1600x1000 again, side by side; another tab, the side panel's own width.
    void scatterBesideTheSettingsInAWideWindow()
    {
        auto w = makeWindow();
        Layout l;
        showTuningTabAt(*w, QSize(1600, 1000), l);
        if (QTest::currentTestFailed())
            return;
        QVERIFY(!l.panel->stacked());
        QVERIFY(!child<QTabBar>(w.get(), "tunePages")->isVisible());
        QWidget *chart = l.panel->chartView();
        for (QWidget *c :
             {chart, static_cast<QWidget *>(child<QProgressBar>(w.get(), "tuneProgress")),
              static_cast<QWidget *>(child<QPushButton>(w.get(), "tuneStart")),
              static_cast<QWidget *>(child<QPushButton>(w.get(), "tuneStop")),
              static_cast<QWidget *>(child<QScrollArea>(w.get(), "tuneSettingsArea"))})
            QVERIFY2(notWhole(c).isEmpty(), qPrintable(notWhole(c)));
        const QRect settings = inWindow(child<QScrollArea>(w.get(), "tuneSettingsArea"));
        qInfo("1600x1000: l.plots %d px (%d on Parameters), settings %d px, scatter %dx%d "
              "(plot area %.0fx%.0f), side l.panel %d, the tab %d (side by side from %d)",
              l.plots->width(), l.plotsOnParameters, settings.width(), chart->width(),
              chart->height(), l.panel->chartView()->chart()->plotArea().width(),
              l.panel->chartView()->chart()->plotArea().height(), l.splitter->sizes().value(1),
              l.panel->width(), l.panel->sideBySideWidth());
        // beside the settings: right of them, at the same height; readable
        QVERIFY(settings.width() >= 300);
        QVERIFY(settings.right() < inWindow(chart).left());
        QVERIFY(settings.top() < inWindow(chart).bottom() &&
                inWindow(chart).top() < settings.bottom());
        QVERIFY2(chart->width() >= 400 && chart->height() >= 250,
                 qPrintable(QStringLiteral("%1x%2").arg(chart->width()).arg(chart->height())));
        // the l.plots: two columns of about 300 px each, as on the other l.tabs at 1024 px
        QVERIFY2(l.plots->width() >= 590, qPrintable(QString::number(l.plots->width())));

        // The narrowest window that shows the panes side by side.
        for (int width = 1500; width >= 1024; width -= 10) {
            w->resize(width, 1000);
            QTRY_COMPARE(w->width(), width);
            QCoreApplication::processEvents();
            if (l.panel->stacked()) {
                qInfo("side by side down to a window %d px wide", width + 10);
                QVERIFY(width + 10 < 1500);
                break;
            }
            QVERIFY2(l.plots->width() >= 590, qPrintable(QString::number(l.plots->width())));
        }
        QVERIFY(l.panel->stacked());
        // Narrowed on the tab: pages, the l.plots with their width on the other l.tabs.
        w->resize(1024, 700);
        QTRY_COMPARE(w->size(), QSize(1024, 700));
        QCoreApplication::processEvents();
        QVERIFY(l.panel->stacked());
        QVERIFY2(std::abs(l.splitter->sizes().value(1) - l.sideBefore) <= 2,
                 qPrintable(QStringLiteral("side %1, was %2")
                                .arg(l.splitter->sizes().value(1))
                                .arg(l.sideBefore)));
        w->resize(1600, 1000);
        QTRY_COMPARE(w->size(), QSize(1600, 1000));
        QCoreApplication::processEvents();
        QVERIFY(!l.panel->stacked());
        QVERIFY(notWhole(chart).isEmpty() && inWindow(chart).left() > settings.right() - 2);
        clickAt(l.tabs->tabBar(), l.tabs->tabBar()->tabRect(0).center());
        QCoreApplication::processEvents();
        QVERIFY(std::abs(l.splitter->sizes().value(1) - l.sideBefore) <= 2);
        QVERIFY(std::abs(l.plots->width() - l.plotsOnParameters) <= 2);
    }

    // The smallest window (1024x700): the side panel keeps its width, so the plots keep
    // theirs (nothing of them cut), and the Tuning tab shows its panes as two pages, Search
    // and Results, under one row with their tabs, Start, Stop and the progress. Both pages
    // reachable by their tabs, each whole; the scatter readable; the user's page kept across
    // a tab switch and a resize; Start shows Results; a click on a point of the scatter
    // selects it.
    void narrowWindowShowsThePanesAsPages()
    {
        auto w = makeWindow();
        Layout l;
        showTuningTabAt(*w, QSize(1024, 700), l);
        if (QTest::currentTestFailed())
            return;
        QVERIFY(l.panel->stacked());
        QVERIFY2(l.plots->width() >= l.plotsOnParameters - 8,
                 qPrintable(QStringLiteral("plots %1 px, %2 on Parameters")
                                .arg(l.plots->width())
                                .arg(l.plotsOnParameters)));
        auto *settingsArea = child<QScrollArea>(w.get(), "tuneSettingsArea");
        QWidget *chart = l.panel->chartView();
        for (const char *name : {"tunePages", "tuneStart", "tuneStop", "tuneProgress"})
            QVERIFY2(notWhole(child<QWidget>(w.get(), name)).isEmpty(),
                     qPrintable(notWhole(child<QWidget>(w.get(), name))));
        // Search: the settings, as wide as they need (nothing cut at the right).
        QCOMPARE(l.panel->page(), TuningPanel::Page::Search);
        QVERIFY2(notWhole(settingsArea).isEmpty(), qPrintable(notWhole(settingsArea)));
        QVERIFY(settingsArea->width() >= settingsArea->minimumWidth());
        QVERIFY(!chart->isVisible());
        // Results, by its tab: the scatter whole and readable, the selected point below.
        clickPage(w.get(), TuningPanel::Page::Results);
        QVERIFY(!settingsArea->isVisible());
        for (QWidget *c :
             {chart, static_cast<QWidget *>(child<QScrollArea>(w.get(), "tuneDetailsArea"))})
            QVERIFY2(notWhole(c).isEmpty(), qPrintable(notWhole(c)));
        const QRectF plotArea = l.panel->chartView()->chart()->plotArea();
        qInfo("1024x700: l.plots %d px (%d on Parameters), settings page %dx%d, scatter %dx%d "
              "(plot area %.0fx%.0f), side l.panel %d",
              l.plots->width(), l.plotsOnParameters, settingsArea->width(), settingsArea->height(),
              chart->width(), chart->height(), plotArea.width(), plotArea.height(),
              l.splitter->sizes().value(1));
        QVERIFY2(chart->width() >= 330 && chart->height() >= 170,
                 qPrintable(QStringLiteral("%1x%2").arg(chart->width()).arg(chart->height())));
        QVERIFY2(plotArea.width() >= 250 && plotArea.height() >= 100,
                 qPrintable(QStringLiteral("%1x%2").arg(plotArea.width()).arg(plotArea.height())));
        // The page's action in sight without scrolling (in the two lines of texts under the
        // scatter it was hidden), and the axes' titles whole along their axes.
        QVERIFY2(notWhole(child<QPushButton>(w.get(), "tuneLoad")).isEmpty(),
                 qPrintable(notWhole(child<QPushButton>(w.get(), "tuneLoad"))));
        for (QAbstractAxis *axis : l.panel->chartView()->chart()->axes()) {
            const int title = QFontMetrics(axis->titleFont()).horizontalAdvance(axis->titleText());
            const double room =
                axis->orientation() == Qt::Vertical ? plotArea.height() : plotArea.width();
            QVERIFY2(title <= room, qPrintable(QStringLiteral("'%1': %2 px along %3 px")
                                                   .arg(axis->titleText())
                                                   .arg(title)
                                                   .arg(room)));
        }
        // The user's choice stays: another tab and back, a resize.
        clickAt(l.tabs->tabBar(), l.tabs->tabBar()->tabRect(0).center());
        showTuningTab(*w);
        QCOMPARE(l.panel->page(), TuningPanel::Page::Results);
        w->resize(1100, 740);
        QTRY_COMPARE(w->size(), QSize(1100, 740));
        QCoreApplication::processEvents();
        QVERIFY(l.panel->stacked());
        QCOMPARE(l.panel->page(), TuningPanel::Page::Results);
        QVERIFY(chart->isVisible());
        w->resize(1024, 700);
        QTRY_COMPARE(w->size(), QSize(1024, 700));
        QCoreApplication::processEvents();

        // A search: set up on Search (keys), Start (above both pages) shows Results.
        runSmallSearch(*w);
        QCOMPARE(l.panel->page(), TuningPanel::Page::Results);
        QVERIFY(l.plots->width() >= l.plotsOnParameters - 8);
        const std::vector<app::TuneRow> &rows = l.panel->rows();
        QTRY_VERIFY_WITH_TIMEOUT(l.panel->overlaysLoaded() == 1, 60000);
        int other = -1;
        for (int i = 0; i < int(rows.size()); ++i)
            if (rows[std::size_t(i)].feasible && i != l.panel->selectedRow())
                other = i;
        if (other >= 0) { // a real click on another point, where the chart draws it
            const app::TuneRow &r = rows[std::size_t(other)];
            QChartView *view = l.panel->chartView();
            const QPoint at = view->mapFromScene(view->chart()->mapToPosition(
                QPointF(r.accuracy, r.smoothness), l.panel->pointSeries()));
            QVERIFY(view->viewport()->rect().contains(at));
            QTest::mouseClick(view->viewport(), Qt::LeftButton, {}, at);
            QCoreApplication::processEvents();
            const app::TuneRow &chosen = rows[std::size_t(l.panel->selectedRow())];
            QVERIFY(std::abs(std::log(chosen.accuracy / r.accuracy)) < 0.05);
            QVERIFY(
                l.panel->detailsText().contains(QStringLiteral("Evaluation %1").arg(chosen.id)));
            // its text first in the two lines under the scatter (the status scrolled away)
            auto *details = child<QLabel>(w.get(), "tuneDetails");
            QWidget *viewport = child<QScrollArea>(w.get(), "tuneDetailsArea")->viewport();
            QTRY_VERIFY2(std::abs(details->mapTo(viewport, QPoint(0, 0)).y()) <= 2,
                         qPrintable(QString::number(details->mapTo(viewport, QPoint(0, 0)).y())));
        }
        // The settings are one click away, the results one click back.
        clickPage(w.get(), TuningPanel::Page::Search);
        QVERIFY(notWhole(settingsArea).isEmpty() && !chart->isVisible());
        clickPage(w.get(), TuningPanel::Page::Results);
        QVERIFY(notWhole(chart).isEmpty());
        // The progress says what it can in its width: "12 / 12", a percentage when narrower.
        auto *progress = child<QProgressBar>(w.get(), "tuneProgress");
        QVERIFY2(progress->fontMetrics().horizontalAdvance(progress->text()) + 8 <=
                     progress->width(),
                 qPrintable(progress->text()));
        QCOMPARE(progress->text(), QStringLiteral("12 / 12"));
        // Another tab: the side l.panel as it was.
        clickAt(l.tabs->tabBar(), l.tabs->tabBar()->tabRect(0).center());
        QCoreApplication::processEvents();
        QVERIFY(std::abs(l.splitter->sizes().value(1) - l.sideBefore) <= 2);
    }

    // A budget whose "done / budget" does not fit the progress bar beside the page tabs
    // shows a percentage (not a cut text); wide, the count.
    void progressTextFitsItsBar()
    {
        auto w = makeWindow();
        TuningPanel *panel = w->tuningPanel();
        auto *progress = child<QProgressBar>(w.get(), "tuneProgress");
        bool first = true;
        for (const QSize size : {QSize(1024, 700), QSize(1600, 1000)}) {
            w->resize(size);
            QTRY_COMPARE(w->size(), size);
            showTuningTab(*w);
            QCoreApplication::processEvents();
            if (first) { // before any search the bar says so (it said "0 / 1"), and it fits
                QVERIFY2(progress->text() == QLatin1String("no search yet") ||
                             progress->text() == QLatin1String("idle"),
                         qPrintable(progress->text()));
                QVERIFY2(progress->fontMetrics().horizontalAdvance(progress->text()) + 8 <=
                             progress->width(),
                         qPrintable(QString::number(progress->width())));
                first = false;
            }
            panel->setBudget(99999);
            panel->setScenarios({QStringLiteral("sma-load-200g")});
            clickButton(*w, "tuneStart");
            QVERIFY2(panel->searching(), qPrintable(panel->statusText()));
            QCoreApplication::processEvents();
            qInfo("%dx%d: progress %d px: '%s'", size.width(), size.height(), progress->width(),
                  qPrintable(progress->text()));
            QVERIFY2(progress->fontMetrics().horizontalAdvance(progress->text()) + 8 <=
                         progress->width(),
                     qPrintable(progress->text()));
            QCOMPARE(progress->text().endsWith(QLatin1String(" / 99999")), size.width() > 1500);
            clickButton(*w, "tuneStop");
            QTRY_VERIFY_WITH_TIMEOUT(!panel->searching(), 120000);
        }
    }

    // The "?" buttons open docs/tuning-guide.md at the section where the choice is made.
    void guideLinksOpenTheGuideSections()
    {
        auto w = makeWindow();
        TuningPanel *panel = w->tuningPanel();
        QStringList opened;
        TuningPanel::Hooks hooks;
        hooks.openGuide = [&](const QString &path, const QString &anchor) {
            opened << path + QLatin1Char('#') + anchor;
        };
        panel->setHooks(hooks);
        showTuningTab(*w);
        for (const char *name :
             {"tuningGuide", "guideScenarios", "guideRanges", "guidePareto", "guideApply"})
            clickButton(*w, name);
        QCOMPARE(opened.size(), 5);
        QFile f(TuningPanel::guidePath());
        QVERIFY2(f.open(QIODevice::ReadOnly), qPrintable(TuningPanel::guidePath()));
        // Every anchor is the slug of a heading of the guide.
        QStringList slugs;
        for (const QString &line : QString::fromUtf8(f.readAll()).split(QLatin1Char('\n')))
            if (line.startsWith(QLatin1Char('#'))) {
                QString s = line.section(QLatin1Char(' '), 1).toLower();
                s.remove(QRegularExpression(QStringLiteral("[^a-z0-9 -]")));
                slugs << s.replace(QLatin1Char(' '), QLatin1Char('-'));
            }
        for (const QString &o : opened) {
            const QString anchor = o.section(QLatin1Char('#'), 1);
            QVERIFY2(anchor.isEmpty() || slugs.contains(anchor), qPrintable(o));
        }
    }
};

QTEST_MAIN(TstTuningPanel)
#include "tst_tuning_panel.moc"
