#pragma once
// The Tuning tab: the automatic tuner (app/tune.h, the same search as `riasmc-tuner tune`)
// from the GUI. Choose the scenarios, the controller family, the ranges of its search space,
// the budget, the plant variations, method, seed and pick; Start runs the search on a worker
// thread (the GUI thread only reads its progress, five times a second) with a progress bar
// and an ETA; the Pareto scatter (accuracy against smoothness, relative to the paper's
// online settings at (1, 1)) grows as the evaluations come in. Clicking a point shows its
// parameters and scores and overlays its run (the first scenario, simulated on a worker
// thread) on the plots; "Load into editor" puts a RIASMC set into the parameter editor as an
// edit: it reaches a run only through the editor's Apply. Below the settings, the history of
// applied sets (ui/apply_history.h) with Undo. The settings scroll in the left pane; Start,
// the progress, the scatter and the selected point stay in view in the right one. Narrower
// than sideBySideWidth() (a 1024-pixel window: the main window widens the side panel only
// where the plots keep their width) the two panes are two pages, Search and Results, under
// one row with the page tabs, Start, Stop and the progress; Start shows Results, the user's
// choice is kept otherwise. The "?" buttons open docs/tuning-guide.md where the choices are
// made.
//
// Safety: a search is refused while a run on hardware is live (hooks.refusal), and one
// running is stopped when such a run starts, so that the tuner's threads do not compete with
// the control loop; nothing here blocks the GUI thread (the E-STOP is an application-wide
// shortcut, ui/operator_guard.h).
//
// Threading: GUI thread; the search and the overlay runs on threads of their own.

#include "app/tune.h"
#include "core/param_table.h"

#include <QElapsedTimer>
#include <QList>
#include <QString>
#include <QWidget>
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

class QChartView;
class QComboBox;
class QHBoxLayout;
class QLabel;
class QListWidget;
class QProgressBar;
class QPushButton;
class QResizeEvent;
class QScatterSeries;
class QScrollArea;
class QSplitter;
class QSpinBox;
class QTabBar;
class QTabWidget;
class QTableWidget;
class QTimer;
class QVBoxLayout;

namespace riasmc::ui {

class ApplyHistory;
class MainWindow;
class SeriesStore;

class TuningPanel : public QWidget
{
    Q_OBJECT
public:
    struct Hooks
    {
        /// Why a search may not run now (empty: it may), e.g. a run on hardware is live.
        std::function<QString()> refusal;
        /// Puts a RIASMC controller section (only the keys to change) into the parameter
        /// editor as an edit, not applied; returns an error or a note for the user (empty:
        /// none), and the set now in the editor in *edited.
        std::function<QString(const QJsonObject &controller, ParamValues *edited)> loadJson;
        /// Puts a RIASMC set into the parameter editor as an edit (the history's undo).
        std::function<QString(const ParamValues &values)> loadValues;
        /// Overlays a run on the plots.
        std::function<void(const QString &name, std::unique_ptr<SeriesStore>)> overlay;
        /// Opens the tuning guide at a section (default: the desktop's viewer).
        std::function<void(const QString &path, const QString &anchor)> openGuide;
    };

    explicit TuningPanel(QWidget *parent = nullptr);
    ~TuningPanel() override;
    void setHooks(Hooks hooks);

    /// Checks exactly these scenarios (built-in preset names).
    void setScenarios(const QStringList &names);
    QStringList scenarios() const;
    /// The controller family to tune (riasmc, flc, pid): rebuilds the ranges.
    void setFamily(const QString &family);
    void setBudget(int budget);
    void setVariations(int k);
    void setMethod(const QString &method);

    /// Starts the search (refused, with the message shown and in *why, when not allowed or
    /// when a setting is invalid).
    bool startSearch(QString *why = nullptr);
    /// Asks the search to stop (it keeps what was evaluated).
    void stopSearch();
    /// Asks the search to stop for a reason named in its end message (e.g. "E-STOP").
    void stopSearch(const QString &reason);
    bool searching() const { return m_worker.joinable(); }
    /// The evaluations received so far.
    const std::vector<app::TuneRow> &rows() const { return m_rows; }
    /// Writes rows() as `tune` writes DIR/evaluations.csv (the folder made); false with why.
    bool saveEvaluations(const QString &path, QString *error) const;
    /// The settings of the last search started.
    const app::TuneSettings *searchSettings() const;
    /// Shows row i (an index of rows()): its parameters and scores; overlays its run.
    void selectRow(int i);
    int selectedRow() const { return m_selected; }
    /// The scatter: chart view and the series of the feasible points.
    QChartView *chartView() const { return m_chartView; }
    QScatterSeries *pointSeries() const { return m_points; }
    QString statusText() const;
    QString detailsText() const;
    /// Overlay runs finished (for tests).
    int overlaysLoaded() const { return m_overlaysLoaded; }
    ApplyHistory *history() const { return m_history; }
    /// The owner applied a set (after replaced before): recorded in the history, named after
    /// the tuned evaluation when it is the one loaded last.
    void recordApplied(const ParamValues &before, const ParamValues &after);

    /// docs/tuning-guide.md of this installation or source tree (empty when not found).
    static QString guidePath();

    /// The two panes (settings | results) as pages: the panel is narrower than
    /// sideBySideWidth().
    enum class Page
    {
        Search,
        Results
    };
    bool stacked() const { return m_stacked; }
    /// The page shown while stacked (the user's choice; Start shows Results).
    Page page() const { return m_page; }
    void showPage(Page page);
    /// The narrowest width at which the panes stand side by side, the scatter still readable.
    int sideBySideWidth() const;

signals:
    void searchFinished();
    void overlayLoaded(int row);

protected:
    void resizeEvent(QResizeEvent *event) override;
    bool eventFilter(QObject *watched, QEvent *event) override;

private:
    /// Side by side or as pages (the run row moves between the results pane and the top).
    void setStacked(bool stacked);
    void applyPage();
    /// The progress as "done / budget" where that fits the bar, else as a percentage.
    void fitProgressText();
    void buildRanges();
    /// The space as SPACE.json from the ranges table. @throws app::ConfigError.
    QJsonObject spaceJson() const;
    void poll();
    void finishSearch();
    void updateScatter();
    void showMessage(const QString &text, bool error);
    void loadSelected();
    void runOverlay(int row);
    void pollOverlay();
    void openGuide(const QString &anchor);
    void checkRefusal();

    Hooks m_hooks;
    QString m_family = QStringLiteral("riasmc");

    // the search
    std::unique_ptr<app::TuneRunner> m_runner;
    std::thread m_worker;
    std::atomic<bool> m_stop{false};
    std::atomic<bool> m_done{false};
    std::atomic<int> m_batchDone{0}, m_batchSize{0};
    std::mutex m_mutex;                 ///< guards m_shared and m_result
    std::vector<app::TuneRow> m_shared; ///< rows handed over by the worker
    bool m_sharedNew = false;
    app::DriveResult m_result;
    std::vector<app::TuneRow> m_rows; ///< the GUI's copy
    QElapsedTimer m_clock;
    bool m_interrupted = false;
    bool m_started = false; ///< a search has started (the progress bar counts)
    QString m_stopReason;

    // the overlay run
    std::thread m_overlayWorker;
    std::atomic<bool> m_overlayDone{false};
    std::atomic<bool> m_overlayStop{false}; ///< set at destruction
    std::unique_ptr<SeriesStore> m_overlayStore;
    QString m_overlayError;
    int m_overlayRow = -1;
    int m_overlaySearch = 0; ///< the search whose point m_overlayRow is
    int m_searchCount = 0;   ///< searches started
    QString m_overlayName;
    int m_overlaysLoaded = 0;

    int m_selected = -1;
    QString m_pendingLoad; ///< what the last "Load into editor" was (for the history)
    ParamValues m_pendingParams;

    QListWidget *m_scenarioList;
    QComboBox *m_familyBox, *m_methodBox, *m_pickBox;
    QSpinBox *m_budget, *m_variations, *m_seed;
    QTableWidget *m_ranges;
    QPushButton *m_start, *m_stopButton, *m_load;
    QProgressBar *m_progress;
    QLabel *m_status, *m_details;
    QChartView *m_chartView;
    QScatterSeries *m_points, *m_front, *m_pick, *m_paper, *m_chosen;
    QTimer *m_timer;
    QScrollArea *m_area;        ///< the settings (left pane)
    QScrollArea *m_detailsArea; ///< the selected point (right pane, under the scatter)
    QSplitter *m_split;         ///< settings | results
    QWidget *m_results;         ///< the results pane
    QVBoxLayout *m_resultsLayout;
    QWidget *m_runRow;  ///< Start, Stop, the progress: atop the results or the pages
    QHBoxLayout *m_top; ///< the pages' row: their tabs and (stacked) the run row
    QTabBar *m_pages;   ///< Search | Results (shown while stacked)
    bool m_stacked = false;
    Page m_page = Page::Search;
    QList<int> m_wideSizes; ///< the splitter's sizes before the panes were stacked
    QHBoxLayout *m_below;   ///< the texts (scrolling) and, beside them, Load into editor
    ApplyHistory *m_history;
};

/// The Pareto plot's accuracy range: the feasible rows' accuracies up to 2.5 times their
/// median (an outlier does not squeeze the others together), always with the paper's 1 and
/// the pick; *beyond gets how many lie past it.
QPair<double, double> paretoAccuracyRange(const std::vector<app::TuneRow> &rows, int pick,
                                          int *beyond = nullptr);

/// Wires the Tuning tab to the main window (refusal while a hardware device is connected,
/// the parameter editor, the plots): ui/tuning_hooks.cpp.
void connectTuningPanel(MainWindow &window, TuningPanel &panel);
/// The side panel's width in splitter (dashboard | side panel) as tabs shows the Tuning tab
/// or leaves it: widened for the tab's side-by-side panes where the plots keep 600 px, and
/// back to the user's own width (kept in before) on another tab or where both do not fit.
void fitSplitterToTuningTab(QSplitter &splitter, const QTabWidget &tabs, const TuningPanel &panel,
                            QList<int> &before);

} // namespace riasmc::ui
