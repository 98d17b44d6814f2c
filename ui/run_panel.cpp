#include "ui/run_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileInfo>
#include <QFormLayout>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSplitter>
#include <QTabWidget>
#include <QVBoxLayout>
#include <cmath>

namespace riasmc::ui {

using State = app::RunController::State;

RunPanel::RunPanel(QWidget *parent) : QGroupBox(tr("Run"), parent)
{
    m_stateLabel = new QLabel;
    m_stateLabel->setObjectName(QStringLiteral("runState"));
    m_stateLabel->setAlignment(Qt::AlignCenter);
    m_stateLabel->setMinimumHeight(30);
    QFont big = m_stateLabel->font();
    big.setPointSize(big.pointSize() + 2);
    big.setBold(true);
    m_stateLabel->setFont(big);
    m_eStop = new QPushButton(tr("E-STOP  (Esc)"));
    m_eStop->setObjectName(QStringLiteral("eStop"));
    m_eStop->setMinimumHeight(56);
    m_eStop->setFont(big);
    m_eStop->setStyleSheet(
        QStringLiteral("QPushButton { background: #c62828; color: white; border: 3px solid #7f0000;"
                       " border-radius: 6px; font-size: 18pt; font-weight: bold; }"
                       " QPushButton:pressed { background: #8e0000; }"));
    m_eStop->setToolTip(
        tr("Emergency stop: hold the device's safe output (recording goes "
           "on). Acts on the press. Shortcut: Esc, in every window of the application, "
           "also with a menu, pop-up or dialog open."));
    m_start = new QPushButton(tr("Start (F5)"));
    m_start->setObjectName(QStringLiteral("start"));
    m_stop = new QPushButton(tr("Stop (Shift+F5)"));
    m_stop->setObjectName(QStringLiteral("stop"));
    m_resetEStop = new QPushButton(tr("Reset E-STOP"));
    m_resetEStop->setObjectName(QStringLiteral("resetEStop"));
    m_resetEStop->setToolTip(tr("Releases the E-STOP latch and starts nothing: during a run the "
                                "output stays at its safe value until Resume (F5) or Stop"));
    m_resetEstimator = new QPushButton(tr("Reset estimator"));
    m_resetEstimator->setObjectName(QStringLiteral("resetEstimator"));
    m_resetEstimator->setToolTip(
        tr("Puts θ̂, σ̂, r back to θ̂(0), σ̂(0), r(0) at the next cycle: the controller "
           "re-adapts from there, and u may drop (on the SMA rig to 0 for about 0.3 s). "
           "Asks first while a run is on."));
    m_controllerBox = new QComboBox;
    m_controllerBox->setObjectName(QStringLiteral("controllerType"));
    m_controllerBox->setToolTip(tr("The controller of the run; each has its own parameters in "
                                   "the Parameters tab"));
    m_presetBox = new QComboBox;
    m_presetBox->setObjectName(QStringLiteral("preset"));
    refreshPresets();
    m_modifiedLabel = new QLabel;
    m_modifiedLabel->setObjectName(QStringLiteral("presetModified"));
    m_scenarioBox = new QComboBox;
    m_scenarioBox->setObjectName(QStringLiteral("scenario"));
    m_paceBox = new QComboBox;
    m_paceBox->setObjectName(QStringLiteral("pace"));
    m_paceBox->addItem(tr("real time"));
    m_paceBox->addItem(tr("10× real time"));
    m_paceBox->addItem(tr("as fast as possible"));
    // The live stream (PlotJuggler's UDP server, a notebook): off unless ticked.
    m_streamBox = new QCheckBox; // its row is labelled: the URL keeps the width (1024x700)
    m_streamBox->setObjectName(QStringLiteral("stream"));
    m_streamBox->setToolTip(tr("Send every sample (decimated to the rate) as JSON over UDP, "
                               "e.g. to PlotJuggler's UDP server (JSON protocol)"));
    m_streamUrl = new QLineEdit(QStringLiteral("udp://127.0.0.1:9870"));
    m_streamUrl->setMinimumWidth(
        m_streamUrl->fontMetrics().horizontalAdvance(m_streamUrl->text() + QStringLiteral("  ")) +
        12); // the default URL never clipped
    m_streamUrl->setObjectName(QStringLiteral("streamUrl"));
    m_streamRate = new QDoubleSpinBox;
    m_streamRate->setObjectName(QStringLiteral("streamRate"));
    m_streamRate->setRange(1.0, 10000.0);
    m_streamRate->setDecimals(0);
    m_streamRate->setValue(50.0);
    m_streamRate->setSuffix(tr(" Hz"));
    m_durationBox = new QDoubleSpinBox;
    m_durationBox->setObjectName(QStringLiteral("duration"));
    m_durationBox->setRange(0.0, 1e6);
    m_durationBox->setDecimals(1);
    m_durationBox->setSuffix(tr(" s"));
    m_durationBox->setSpecialValueText(tr("as in preset"));
    m_messageLabel = new QLabel;
    m_messageLabel->setObjectName(QStringLiteral("runMessage"));
    m_messageLabel->setWordWrap(false); // elided to two lines by showMessage()
    m_messageLabel->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_metricsLabel = new QLabel;
    m_metricsLabel->setObjectName(QStringLiteral("metrics"));
    m_metricsLabel->setWordWrap(false); // two lines of its own (no height-for-width);
    // Fixed heights, and no say in the panel's width: a long message (a path) neither moves
    // the buttons below nor widens the panel. The whole text is in the tooltip.
    const int line = m_messageLabel->fontMetrics().lineSpacing();
    for (QLabel *l : {m_messageLabel, m_metricsLabel}) {
        l->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Fixed);
        l->setAlignment(Qt::AlignLeft | Qt::AlignTop);
    }
    m_messageLabel->setFixedHeight(2 * line + 4);
    m_metricsLabel->setFixedHeight(2 * line + 4);

    auto *runLayout = new QVBoxLayout(this);
    runLayout->setSpacing(4);
    runLayout->setContentsMargins(6, 4, 6, 4);
    runLayout->addWidget(m_stateLabel);
    runLayout->addWidget(m_eStop);
    auto *buttons = new QGridLayout;
    buttons->addWidget(m_start, 0, 0);
    buttons->addWidget(m_stop, 0, 1);
    buttons->addWidget(m_resetEstimator, 1, 0);
    buttons->addWidget(m_resetEStop, 1, 1);
    runLayout->addLayout(buttons);
    auto *choose = new QFormLayout;
    auto *presetRow = new QHBoxLayout;
    presetRow->addWidget(m_presetBox, 1);
    presetRow->addWidget(m_modifiedLabel);
    choose->addRow(tr("Preset"), presetRow);
    choose->addRow(tr("Controller"), m_controllerBox);
    choose->addRow(tr("Scenario"), m_scenarioBox);
    auto *timing = new QHBoxLayout;
    timing->addWidget(m_durationBox, 1);
    timing->addWidget(new QLabel(tr("Pacing")));
    timing->addWidget(m_paceBox, 2);
    choose->addRow(tr("Duration"), timing);
    auto *streamRow = new QHBoxLayout;
    streamRow->addWidget(m_streamBox);
    streamRow->addWidget(m_streamUrl, 1);
    streamRow->addWidget(m_streamRate);
    choose->addRow(tr("Stream"), streamRow);
    runLayout->addLayout(choose);
    runLayout->addWidget(m_metricsLabel);
    runLayout->addWidget(m_messageLabel);
}

void RunPanel::refreshPresets()
{
    const QString current = m_presetBox->currentData().toString();
    QList<QPair<QString, QString>> files; // loaded from elsewhere: kept
    for (int i = 0; i < m_presetBox->count(); ++i) {
        const QString data = m_presetBox->itemData(i).toString();
        if (data.endsWith(QLatin1String(".json")) || data.contains(QLatin1Char('/')))
            files.append({m_presetBox->itemText(i), data});
    }
    const QSignalBlocker block(m_presetBox);
    m_presetBox->clear();
    for (const auto &[name, description] : app::availablePresets()) {
        m_presetBox->addItem(name, name);
        m_presetBox->setItemData(m_presetBox->count() - 1, description, Qt::ToolTipRole);
    }
    for (const auto &[text, path] : files)
        m_presetBox->addItem(text, path);
    const int i = m_presetBox->findData(current);
    if (i >= 0)
        m_presetBox->setCurrentIndex(i);
}

void RunPanel::showState(const app::RunController &run, const QString &text)
{
    const State state = run.state();
    const bool running = state == State::Running;
    const bool latched = run.eStopLatched(); // in every state
    const bool held = run.held();            // reset during a run: Resume or Stop next
    m_stateLabel->setText(text);
    QString colour = QStringLiteral("#546e7a");
    if (latched || state == State::Fault)
        colour = QStringLiteral("#c62828");
    else if (held || state == State::Connected || state == State::Stopping)
        colour = QStringLiteral("#ef6c00");
    else if (running)
        colour = QStringLiteral("#2e7d32");
    m_stateLabel->setStyleSheet(
        QStringLiteral("background: %1; color: white; border-radius: 4px;").arg(colour));
    // Start is refused while the E-STOP is latched; after its reset during a run it resumes.
    m_start->setText(held ? tr("Resume (F5)") : tr("Start (F5)"));
    m_start->setToolTip(held      ? tr("The E-STOP was reset: the output is held at its safe value "
                                            "until you Resume (or Stop)")
                        : latched ? tr("Refused while the E-STOP is latched: Reset E-STOP "
                                       "first (the reset starts nothing)")
                                  : QString());
    m_start->setEnabled(!latched && (held || (!running && state != State::Stopping)));
    m_stop->setEnabled(running);
    m_resetEStop->setEnabled(latched);
    m_resetEstimator->setEnabled(run.canResetEstimator());
    // What the device was configured from stays as it is while a session is open.
    setConfigurable(!run.session() && state != State::Stopping);
}

void RunPanel::setConfigurable(bool configurable)
{
    for (QWidget *w :
         std::initializer_list<QWidget *>{m_presetBox, m_controllerBox, m_scenarioBox, m_paceBox,
                                          m_durationBox, m_streamBox, m_streamUrl, m_streamRate})
        w->setEnabled(configurable); // the screen shows what is running (and streaming)
}

void RunPanel::showMessage(const QString &text, bool error)
{
    // Two lines at most, broken by hand (no word wrap: the run box's height is fixed), each
    // elided to the label's width; the whole text on hover and in the status bar.
    QString shown = text;
    const int width = m_messageLabel->width() - 4;
    if (width > 50) {
        const QFontMetrics fm(m_messageLabel->font());
        QStringList lines{QString()};
        for (const QString &word : text.split(QLatin1Char(' '))) {
            const QString next =
                lines.last().isEmpty() ? word : lines.last() + QLatin1Char(' ') + word;
            if (fm.horizontalAdvance(next) <= width || lines.last().isEmpty())
                lines.last() = next;
            else
                lines << word;
        }
        if (lines.size() > 2) {
            lines[1] = lines.mid(1).join(QLatin1Char(' '));
            lines = lines.mid(0, 2);
        }
        for (QString &l : lines)
            l = fm.elidedText(l, Qt::ElideRight, width); // the cause comes first
        shown = lines.join(QLatin1Char('\n'));
    }
    m_messageLabel->setText(shown);
    m_messageLabel->setToolTip(text);
    m_messageLabel->setStyleSheet(error ? QStringLiteral("color: #b00020;") : QString());
}

namespace {

QString fmt(double v, int digits = 4)
{
    return std::isfinite(v) ? QString::number(v, 'g', digits) : QStringLiteral("–");
}

} // namespace

void RunPanel::showMetrics(const app::RunStats &stats, double scale, const QString &unit)
{
    const Metrics &m = stats.metrics;
    m_metricsLabel->setText(
        tr("<b>RMSE</b> %2 %3 · <b>MAD</b> %4 %3 · %1 samples<br><b>max overshoot</b> %5 · "
           "<b>settling</b> %6")
            .arg(stats.samples)
            .arg(fmt(m.rmse * scale, 3))
            .arg(unit)
            .arg(fmt(m.mad * scale, 3))
            .arg(m.segments > 0 ? fmt(m.maxOvershootPct, 3) + QStringLiteral(" %")
                                : QStringLiteral("—"))
            .arg(m.segments == 0                 ? QStringLiteral("—")
                 : std::isfinite(m.settlingTime) ? fmt(m.settlingTime) + QStringLiteral(" s")
                                                 : tr("not settled")));
}

QWidget *sidePanel(RunPanel *panel, QTabWidget *tabs)
{
    auto *side = new QWidget;
    auto *sideLayout = new QVBoxLayout(side);
    sideLayout->setContentsMargins(4, 4, 4, 4);
    // The run box keeps its full height (it has no word-wrapped text to trade height for
    // width): the tabs below take what is left.
    panel->setSizePolicy(QSizePolicy::Preferred, QSizePolicy::Fixed);
    panel->ensurePolished(); // style sheet fonts applied: its real height
    panel->setFixedHeight(panel->minimumSizeHint().height());
    // The tabs take what is left (their pages scroll), never the run box's share: a
    // vertical splitter holds both to their minimum heights (a box layout gave the run box
    // less than its fixed height at 1024x700, the tabs covering its last lines).
    tabs->setMinimumHeight(200);
    auto *sideSplit = new QSplitter(Qt::Vertical);
    sideSplit->setObjectName(QStringLiteral("sideSplitter"));
    sideSplit->addWidget(panel);
    sideSplit->addWidget(tabs);
    sideSplit->setCollapsible(0, false);
    sideSplit->setCollapsible(1, false);
    sideSplit->setStretchFactor(0, 0);
    sideSplit->setStretchFactor(1, 1);
    sideLayout->addWidget(sideSplit, 1);
    side->setMinimumWidth(340);
    return side;
}

QString liveStatsText(const app::RunStats &st)
{
    return RunPanel::tr("cycles %1, stale %2, overruns %3; wake-up latency mean %4 µs, max %5 µs; "
                        "compute max %6 µs; telemetry dropped %7")
        .arg(st.samples)
        .arg(st.staleCycles)
        .arg(st.latency.overruns)
        .arg(fmt(st.latency.meanUs, 3))
        .arg(fmt(st.latency.maxUs, 3))
        .arg(fmt(st.computeMaxUs, 3))
        .arg(st.droppedSamples);
}

QString endStatsText(const app::RunEnd &end, const app::RunStats &stats)
{
    const dev::DeviceStats &st = end.deviceStats;
    const QString clock = st.clockRatio > 0.0
                              ? RunPanel::tr("; device clock %1 × the host's (%2 ppm)")
                                    .arg(QString::number(st.clockRatio, 'f', 6))
                                    .arg(QString::asprintf("%+.0f", (st.clockRatio - 1.0) * 1e6))
                              : QString();
    return RunPanel::tr("frames sent %1, received %2, lost %3, late %4, corrupt %5; stale "
                        "cycles %6, overruns %7; wake-up latency mean %8 µs, p99 %10 µs, max %9 µs")
               .arg(st.framesSent)
               .arg(st.framesReceived)
               .arg(st.lostFrames)
               .arg(st.lateFrames)
               .arg(st.errorFrames)
               .arg(stats.staleCycles)
               .arg(end.latency.overruns)
               .arg(fmt(end.latency.meanUs, 3))
               .arg(fmt(end.latency.maxUs, 3))
               .arg(fmt(end.latency.p99Us, 3)) +
           clock;
}

void RunPanel::showModified(const QStringList &diff, const QString &presetName)
{
    if (diff.isEmpty()) {
        m_modifiedLabel->setText(QString());
        m_modifiedLabel->setToolTip(QString());
        return;
    }
    m_modifiedLabel->setText(tr("<b>modified</b> (%1)").arg(diff.size()));
    m_modifiedLabel->setStyleSheet(QStringLiteral("color: #b35c00;"));
    m_modifiedLabel->setToolTip(
        tr("Differs from preset %1:\n%2")
            .arg(QFileInfo(presetName).fileName(), diff.join(QLatin1Char('\n'))));
}

void RunPanel::setControllerChoices(bool baselines)
{
    const QSignalBlocker block(m_controllerBox);
    m_controllerBox->clear();
    m_controllerBox->addItem(tr("RIASMC"), QStringLiteral("riasmc"));
    if (baselines) { // the baselines model the SMA rig
        m_controllerBox->addItem(tr("PID (baseline)"), QStringLiteral("pid"));
        m_controllerBox->addItem(tr("FLC (baseline)"), QStringLiteral("flc"));
    }
}

void RunPanel::selectController(const QString &type)
{
    const int i = m_controllerBox->findData(type);
    if (i >= 0)
        m_controllerBox->setCurrentIndex(i);
}

void RunPanel::setPace(app::RunController::Pace pace)
{
    m_paceBox->setCurrentIndex(static_cast<int>(pace));
}

app::RunController::Pace RunPanel::pace() const
{
    return static_cast<app::RunController::Pace>(m_paceBox->currentIndex());
}

QString RunPanel::streamUrl() const
{
    return m_streamBox->isChecked() ? m_streamUrl->text().trimmed() : QString();
}

double RunPanel::streamRate() const
{
    return m_streamRate->value();
}

} // namespace riasmc::ui
