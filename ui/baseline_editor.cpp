#include "ui/baseline_editor.h"

#include "app/run_config.h"

#include <QFormLayout>
#include <QJsonArray>
#include <QLabel>
#include <QLineEdit>
#include <QRegularExpression>
#include <QVBoxLayout>

namespace riasmc::ui {

namespace {

struct Key
{
    const char *type, *key, *label, *unit;
    bool list;
};

const Key kKeys[] = {
    {"pid", "kp", "K_p (proportional gain)", "A/m", false},
    {"pid", "ki", "K_i (integral gain)", "1/s · K_p units", false},
    {"pid", "kd", "K_d (derivative gain)", "s · K_p units", false},
    {"pid", "derivative_tau", "T_f (derivative filter)", "s", false},
    {"pid", "tracking_time", "T_t (anti-windup, 0: conditional)", "s", false},
    {"pid", "bias", "bias (feed-forward)", "A", false},
    {"flc", "poles", "closed-loop poles p1, p2, p3", "rad/s", true},
    {"flc", "observer_pole", "observer pole", "rad/s", false},
    {"flc", "reference_pole", "reference-model pole (0: none)", "rad/s", false},
};

QString number(double v)
{
    return QString::number(v, 'g', 10);
}

} // namespace

BaselineEditor::BaselineEditor(QWidget *parent) : QWidget(parent)
{
    m_title = new QLabel;
    m_title->setWordWrap(true);
    auto *layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->addWidget(m_title);
    m_form = new QFormLayout;
    layout->addLayout(m_form);
}

void BaselineEditor::setController(const QString &type, const QJsonObject &controller)
{
    m_type = type;
    while (m_form->rowCount() > 0)
        m_form->removeRow(0);
    m_fields.clear();
    if (type != QLatin1String("pid") && type != QLatin1String("flc")) {
        m_title->clear();
        hide();
        return;
    }
    // The values the run would use: the preset's keys over the defaults.
    QJsonObject probe;
    QJsonObject c = controller;
    c[QStringLiteral("type")] = type;
    probe[QStringLiteral("controller")] = c;
    app::RunConfig config;
    try {
        config = app::buildRunConfig(probe);
    } catch (const app::ConfigError &) {
    }
    m_title->setText(type == QLatin1String("pid")
                         ? tr("<b>PID</b> baseline (parallel form, filtered derivative, "
                              "back-calculation anti-windup); limits: u_min, u_max.")
                         : tr("<b>FLC</b> baseline (feedback linearisation of the SMA model "
                              "with an observer); current limits: u_min, u_max."));
    for (const Key &k : kKeys) {
        if (type != QLatin1String(k.type))
            continue;
        QString value;
        const QString key = QLatin1String(k.key);
        if (type == QLatin1String("pid")) {
            const PidParams &p = config.pid;
            const std::map<QString, double> v = {
                {QStringLiteral("kp"), p.kp},
                {QStringLiteral("ki"), p.ki},
                {QStringLiteral("kd"), p.kd},
                {QStringLiteral("derivative_tau"), p.derivativeTau},
                {QStringLiteral("tracking_time"), p.trackingTime},
                {QStringLiteral("bias"), p.bias}};
            value = number(v.at(key));
        } else if (key == QLatin1String("poles")) {
            value = QStringLiteral("%1, %2, %3")
                        .arg(number(config.flc.poles[0]), number(config.flc.poles[1]),
                             number(config.flc.poles[2]));
        } else {
            value = number(key == QLatin1String("observer_pole") ? config.flc.observerPole
                                                                 : config.flc.referencePole);
        }
        auto *e = new QLineEdit(value);
        e->setObjectName(type + QLatin1Char('_') + QLatin1String(k.key));
        e->setToolTip(tr("controller.%1.%2 in %3 (taken at the next Start)")
                          .arg(type, QLatin1String(k.key), QLatin1String(k.unit)));
        m_form->addRow(tr(k.label), e);
        m_fields[type + QLatin1Char('.') + QLatin1String(k.key)] = e;
    }
    show();
}

bool BaselineEditor::apply(QJsonObject &controller, QString *why) const
{
    if (m_fields.empty())
        return true;
    QJsonObject section = controller.value(m_type).toObject();
    for (const auto &[name, field] : m_fields) {
        const QString key = name.section(QLatin1Char('.'), 1);
        const QString text = field->text().trimmed();
        static const QRegularExpression sep(QStringLiteral("[,;\\s]+"));
        const QStringList parts = text.split(sep, Qt::SkipEmptyParts);
        QJsonArray values;
        for (const QString &p : parts) {
            bool ok = false;
            const double v = p.toDouble(&ok);
            if (!ok) {
                if (why)
                    *why = tr("controller.%1 = '%2' is invalid: not a number").arg(name, text);
                return false;
            }
            values.append(v);
        }
        const bool list = key == QLatin1String("poles");
        if (values.isEmpty() || (!list && values.size() != 1)) {
            if (why)
                *why = tr("controller.%1 = '%2' is invalid: expected %3")
                           .arg(name, text, list ? tr("three numbers") : tr("one number"));
            return false;
        }
        section[key] = list ? QJsonValue(values) : values.first();
    }
    controller[m_type] = section;
    return true;
}

} // namespace riasmc::ui
