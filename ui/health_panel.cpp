#include "ui/health_panel.h"

#include "ui/named_widget.h"

#include <QFormLayout>
#include <QLabel>
#include <QVBoxLayout>
#include <cmath>

namespace riasmc::ui {

namespace {

constexpr const char *kColumns[] = {"health_update", "health_excitation", "health_variation",
                                    "health_drift",  "health_sigma",      "health_rcond",
                                    "health_warning"};

QString number(double v, int digits = 3)
{
    return QString::number(v, 'g', digits);
}

} // namespace

HealthPanel::HealthPanel(QWidget *parent) : QWidget(parent)
{
    setObjectName(QStringLiteral("healthPanel"));
    auto *layout = new QVBoxLayout(this);
    m_status = named<QLabel>("healthStatus");
    m_status->setWordWrap(true);
    layout->addWidget(m_status);
    auto *form = new QFormLayout;
    const char *names[kRows] = {"healthUpdate", "healthExcitation", "healthVariation",
                                "healthDrift",  "healthSigma",      "healthRcond"};
    const QString labels[kRows] = {tr("Updates (dead zone)"),
                                   tr("Excitation (λmin)"),
                                   tr("Variation"),
                                   tr("θ̂ drift"),
                                   tr("σ̂ growth"),
                                   tr("Placement rcond")};
    const QString tips[kRows] = {
        tr("Share of the last window's samples in which the dead zone let the estimator update "
           "θ̂ and σ̂ (λ > 0)"),
        tr("Smallest eigenvalue of the last window's regressor matrix, normalised by its "
           "diagonal: 0 when the regressor stays on a line (nothing to learn), 1 when its "
           "components vary independently"),
        tr("Share of the regressor's energy in its variation over the last window: near 0 on a "
           "constant reference without disturbance (nothing to learn from); the starving "
           "warning is judged on it"),
        tr("Relative change of θ̂ over the last window, per second"),
        tr("Growth of σ̂ (the dead zone's bound) over the last window, per second"),
        tr("Reciprocal condition number of the pole-placement (Diophantine) matrix: near 0, "
           "B̂ and Â(1 − z⁻¹) nearly share a root")};
    for (int i = 0; i < kRows; ++i) {
        m_values[i] = named<QLabel>(names[i]);
        m_values[i]->setToolTip(tips[i]);
        m_values[i]->setTextInteractionFlags(Qt::TextSelectableByMouse);
        form->addRow(labels[i], m_values[i]);
    }
    layout->addLayout(form);
    m_warningText = named<QLabel>("healthWarnings");
    m_warningText->setWordWrap(true);
    layout->addWidget(m_warningText);
    layout->addStretch(1);
    configure({}, 1.0, QString());
    refresh();
}

void HealthPanel::configure(const std::vector<std::string> &extraNames, double yScale,
                            const QString &yDisplayUnit, const HealthSettings &limits)
{
    for (int i = 0; i <= kRows; ++i) {
        m_column[i] = -1;
        for (std::size_t j = 0; j < extraNames.size(); ++j)
            if (extraNames[j] == kColumns[i])
                m_column[i] = static_cast<int>(j);
    }
    for (double &v : m_value)
        v = kNaN;
    m_haveSample = m_estimator = false;
    m_warnings = 0;
    m_t = 0.0;
    m_yScale = yScale;
    m_yUnit = yDisplayUnit;
    m_limits = limits;
    for (QString &r : m_reason)
        r.clear();
    m_dirty = true;
}

void HealthPanel::append(const Sample &sample)
{
    if (m_column[kRows] < 0 || m_column[kRows] >= sample.nExtra)
        return;
    m_haveSample = true;
    m_estimator = sample.nb > 0;
    m_t = sample.t;
    for (int i = 0; i < kRows; ++i)
        m_value[i] = sample.extra[m_column[i]];
    const double w = sample.extra[m_column[kRows]];
    m_warnings = std::isfinite(w) ? static_cast<std::uint32_t>(w) : 0u;
    m_dirty = true;
}

void HealthPanel::addEvent(double t, const QString &text)
{
    if (!text.startsWith(QLatin1String("health warning: ")))
        return;
    const QString reason = text.mid(16);
    const int which = reason.startsWith(QLatin1String("starved"))    ? 0
                      : reason.startsWith(QLatin1String("drifting")) ? 1
                                                                     : 2;
    m_reason[which] = tr("%1 (at t = %2 s)").arg(reason, number(t, 4));
    m_dirty = true;
}

void HealthPanel::refresh()
{
    if (!m_dirty)
        return;
    m_dirty = false;
    auto show = [&](int row, const QString &text, bool bad) {
        m_values[row]->setText(text);
        m_values[row]->setStyleSheet(
            text == QLatin1String("—") ? QString()
                                       : (bad ? QStringLiteral("color: #c62828; font-weight: bold;")
                                              : QStringLiteral("color: #2e7d32;")));
    };
    if (m_column[kRows] < 0 || !m_haveSample || !m_estimator) {
        m_status->setText(m_column[kRows] < 0 ? tr("Health: not computed for this run.")
                          : !m_haveSample     ? tr("Health: waiting for the run's samples.")
                                              : tr("Health: this controller has no estimator "
                                                       "(FLC, PID): nothing to watch."));
        for (int i = 0; i < kRows; ++i)
            show(i, QStringLiteral("—"), false);
        m_warningText->clear();
        return;
    }
    const bool judged = std::isfinite(m_value[kExcitation]);
    m_status->setText(
        judged
            ? tr("Health at t = %1 s, over the last %2 s:")
                  .arg(number(m_t, 4), number(m_limits.windowSeconds))
            : tr("Health: the first %1 s window is filling.").arg(number(m_limits.windowSeconds)));
    auto value = [&](int row, const QString &text, bool bad) {
        show(row, std::isfinite(m_value[row]) ? text : QStringLiteral("—"), bad);
    };
    value(kUpdate, QStringLiteral("%1 %").arg(number(100.0 * m_value[kUpdate])), false);
    value(kExcitation, number(m_value[kExcitation], 2), false);
    value(kVariation, number(m_value[kVariation], 2), m_value[kVariation] < m_limits.minVariation);
    value(kDrift, tr("%1 /s").arg(number(m_value[kDrift], 2)), m_value[kDrift] > m_limits.maxDrift);
    value(kSigma, tr("%1 %2/s").arg(number(m_value[kSigma] * m_yScale, 2), m_yUnit),
          (m_warnings & kHealthDrifting) != 0);
    if (std::isfinite(m_value[kRcond]))
        value(kRcond, number(m_value[kRcond], 2), m_value[kRcond] < m_limits.minRcond);
    else
        show(kRcond, tr("— (fixed weights: no solve)"), false);

    QStringList lines;
    const HealthWarning bits[3] = {kHealthStarved, kHealthDrifting, kHealthPlacement};
    const QString names[3] = {tr("starved"), tr("drifting"), tr("placement near singular")};
    for (int i = 0; i < 3; ++i)
        if (m_warnings & bits[i])
            lines << (m_reason[i].isEmpty() ? names[i] : m_reason[i]);
    if (lines.isEmpty()) {
        m_warningText->setText(judged ? tr("No warning.") : QString());
        m_warningText->setStyleSheet(QString());
    } else {
        m_warningText->setText(tr("Warning: %1").arg(lines.join(QStringLiteral("\n"))));
        m_warningText->setStyleSheet(QStringLiteral("color: #c62828; font-weight: bold;"));
    }
}

QString HealthPanel::text() const
{
    QStringList parts{m_status->text()};
    for (int i = 0; i < kRows; ++i)
        parts << m_values[i]->text();
    parts << m_warningText->text();
    return parts.join(QLatin1Char('\n'));
}

} // namespace riasmc::ui
