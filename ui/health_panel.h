#pragma once
// The Health tab: the adaptation's health of the run on screen (core/adaptation_health.h),
// live. One row per figure, its value coloured by its limit (green inside, red beyond):
// the share of samples the dead zone let the estimator update, the regressor's excitation
// (its smallest normalised eigenvalue) and variation (what the starving warning judges),
// theta-hat's drift rate, sigma-hat's growth, the placement's rcond; under them the warnings
// in force, each with its reason (the text of the event that raised it) and when it came.
// It reads the health_* columns of the samples (the GUI's runs always compute them) and
// shows only what the run computed: "no estimator" for the baselines, "not computed" for a
// run without the columns.
//
// Threading: GUI thread only. append() is cheap (keeps the latest sample's values); refresh()
// writes the labels, once per frame.

#include "core/adaptation_health.h"
#include "core/sample.h"

#include <QString>
#include <QWidget>
#include <string>
#include <vector>

class QLabel;

namespace riasmc::ui {

class HealthPanel : public QWidget
{
    Q_OBJECT
public:
    explicit HealthPanel(QWidget *parent = nullptr);

    /// A new run: the extra columns' names (CsvLayout::extraNames), the unit of y and the
    /// display scale of y (1000 for m shown in mm), the limits in force. Clears the figures.
    void configure(const std::vector<std::string> &extraNames, double yScale,
                   const QString &yDisplayUnit, const HealthSettings &limits = HealthSettings{});
    /// The latest sample (cheap: no drawing).
    void append(const Sample &sample);
    /// An event's text: a health warning's reason is kept and shown.
    void addEvent(double t, const QString &text);
    /// Writes the labels (once per frame).
    void refresh();

    /// What the panel shows (for the tests and the screen reader): the rows and warnings.
    QString text() const;
    /// The warnings in force (HealthWarning bits), as the last sample says.
    std::uint32_t warnings() const { return m_warnings; }

private:
    enum Row
    {
        kUpdate,
        kExcitation,
        kVariation,
        kDrift,
        kSigma,
        kRcond,
        kRows
    };
    int m_column[kRows + 1]; ///< index in Sample::extra of each health column, -1: absent
    double m_value[kRows];
    bool m_haveSample = false, m_estimator = false, m_dirty = true;
    std::uint32_t m_warnings = 0;
    double m_t = 0.0;
    double m_yScale = 1.0;
    QString m_yUnit;
    HealthSettings m_limits;
    QString m_reason[3]; ///< starved, drifting, placement: the raising event's text and time
    QLabel *m_status = nullptr;
    QLabel *m_values[kRows] = {};
    QLabel *m_warningText = nullptr;
};

} // namespace riasmc::ui
