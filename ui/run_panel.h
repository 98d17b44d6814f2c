#pragma once
// The run panel: the "Run" box always visible on the right of the main window: the run
// state, the E-STOP button, Start / Stop / Reset estimator / Reset E-STOP, the preset (with
// "modified"), controller, scenario, duration, pacing and live stream choices, the live
// metrics and the last message. It holds no run logic: the main window forwards its buttons
// to the app::RunController and shows the controller's state here.
//
// Its height is fixed (two lines each for the metrics and the message, elided): a long
// message neither moves the buttons nor widens the panel.
//
// Threading: GUI thread only.

#include "app/run_controller.h"

#include <QGroupBox>

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QPushButton;
class QTabWidget;

namespace riasmc::ui {

class RunPanel : public QGroupBox
{
    Q_OBJECT
public:
    explicit RunPanel(QWidget *parent = nullptr);

    /// The state label, its colour and which buttons and choices are enabled.
    void showState(const app::RunController &run, const QString &text);
    /// Two lines at most, elided to the width; the whole text on hover.
    void showMessage(const QString &text, bool error);
    /// The live metrics (y scaled to the display unit).
    void showMetrics(const app::RunStats &stats, double scale, const QString &unit);
    /// "modified (N)" with the differences on hover; empty: not modified.
    void showModified(const QStringList &diff, const QString &presetName);
    /// The controller switch's choices: RIASMC, and the baselines where they apply.
    void setControllerChoices(bool baselines);
    void selectController(const QString &type);
    void setPace(app::RunController::Pace pace);
    app::RunController::Pace pace() const;
    /// udp://HOST:PORT when the stream is ticked, else empty; its rate.
    QString streamUrl() const;
    double streamRate() const;

    QPushButton *startButton() const { return m_start; }
    QPushButton *stopButton() const { return m_stop; }
    QPushButton *eStopButton() const { return m_eStop; }
    QPushButton *resetEStopButton() const { return m_resetEStop; }
    QPushButton *resetEstimatorButton() const { return m_resetEstimator; }
    QComboBox *presetBox() const { return m_presetBox; }
    /// The preset list again: the built-ins, then the user presets (app::availablePresets());
    /// a preset loaded from a file elsewhere stays in it. The current choice is kept.
    void refreshPresets();
    QComboBox *scenarioBox() const { return m_scenarioBox; }
    QComboBox *controllerBox() const { return m_controllerBox; }
    QComboBox *paceBox() const { return m_paceBox; }
    QDoubleSpinBox *durationBox() const { return m_durationBox; }
    /// The choices that configure the run (locked while a session is open).
    void setConfigurable(bool configurable);

private:
    QLabel *m_stateLabel, *m_messageLabel, *m_metricsLabel, *m_modifiedLabel;
    QPushButton *m_start, *m_stop, *m_eStop, *m_resetEStop, *m_resetEstimator;
    QComboBox *m_presetBox, *m_scenarioBox, *m_paceBox, *m_controllerBox;
    QCheckBox *m_streamBox;
    QLineEdit *m_streamUrl;
    QDoubleSpinBox *m_streamRate, *m_durationBox;
};

/// The right side of the main window: the run panel at its full height over the tabs,
/// which take what is left (a splitter keeps both at their minimum heights).
QWidget *sidePanel(RunPanel *panel, QTabWidget *tabs);
/// The device panel's statistics: live (the engine's), and at the end of a run.
QString liveStatsText(const app::RunStats &stats);
QString endStatsText(const app::RunEnd &end, const app::RunStats &stats);

} // namespace riasmc::ui
