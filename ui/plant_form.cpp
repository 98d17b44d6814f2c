#include "ui/plant_form.h"

#include "core/plant_schema.h"
#include "ui/settings_form.h"

#include <QComboBox>
#include <QJsonArray>
#include <QLabel>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

namespace riasmc::ui {

namespace {

QString fmt(double v)
{
    return QString::number(v, 'g', 4);
}

bool sameValue(const SettingValue &a, const SettingValue &b)
{
    auto num = [](const SettingValue &v, double &out) {
        if (const double *d = std::get_if<double>(&v))
            out = *d;
        else if (const long long *i = std::get_if<long long>(&v))
            out = static_cast<double>(*i);
        else
            return false;
        return true;
    };
    double x = 0, y = 0;
    if (num(a, x) && num(b, y))
        return x == y || std::abs(x - y) <= 1e-12 * std::max(std::abs(x), std::abs(y));
    return a == b;
}

} // namespace

PlantForm::PlantForm(QWidget *parent) : QWidget(parent)
{
    m_form = new SettingsForm(QStringLiteral("plant_"));
    m_schedules = new QLabel;
    m_schedules->setObjectName(QStringLiteral("plantSchedules"));
    m_schedules->setWordWrap(true);
    m_schedules->setTextInteractionFlags(Qt::TextSelectableByMouse);
    auto *layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 4, 0, 0);
    auto *title = new QLabel(tr("<b>Simulated plant</b>"));
    layout->addWidget(title);
    layout->addWidget(m_form);
    layout->addWidget(m_schedules);
    connect(m_form, &SettingsForm::edited, this, [this] {
        // A new plant type has settings of its own: the form follows it.
        const auto v = m_form->values();
        const auto it = v.find("type");
        if (it != v.end()) {
            const QString type = QString::fromStdString(std::get<std::string>(it->second));
            if (type != m_type) {
                // Not from inside the type field's own signal (the rebuild deletes it). The
                // new type starts from its defaults (noise_std means something else there),
                // keeping the seed.
                QJsonObject keep;
                keep.insert(QStringLiteral("seed"), plant().value(QStringLiteral("seed")));
                m_type = type;
                QMetaObject::invokeMethod(
                    this,
                    [this, type, keep] {
                        rebuild(type, keep);
                        showSchedules();
                        emit edited();
                    },
                    Qt::QueuedConnection);
            }
        }
        emit edited();
    });
    setPlant({});
}

void PlantForm::setPlant(const QJsonObject &plant)
{
    m_given = plant;
    rebuild(plant.value(QStringLiteral("type")).toString(QStringLiteral("paper-section5")), plant);
    showSchedules();
}

void PlantForm::clear()
{
    m_given = QJsonObject();
    m_type.clear();
    m_form->build({}, {});
    m_schedules->clear();
}

void PlantForm::rebuild(const QString &type, const QJsonObject &values)
{
    m_type = type;
    Settings given;
    const std::vector<SettingSpec> specs = plantSettingSpecs(type.toStdString());
    for (const SettingSpec &spec : specs) {
        const QJsonValue v = values.value(QString::fromStdString(spec.key));
        if (spec.key == "type")
            given[spec.key] = type.toStdString();
        else if (v.isDouble())
            given[spec.key] = spec.type == SettingSpec::Type::Int
                                  ? SettingValue(static_cast<long long>(v.toDouble()))
                                  : SettingValue(v.toDouble());
    }
    m_form->build(specs, given);
}

QJsonObject PlantForm::plant() const
{
    const std::string type = m_type.toStdString();
    const std::vector<SettingSpec> specs = plantSettingSpecs(type);
    const std::vector<std::string> schedules = plantScheduleKeys(type);
    // What the form does not show: the schedules, and keys the schema does not know (the
    // factory refuses those at Connect, naming them).
    QJsonObject out;
    const bool sameType =
        m_given.value(QStringLiteral("type")).toString(QStringLiteral("paper-section5")) == m_type;
    for (auto it = m_given.begin(); it != m_given.end(); ++it) {
        const std::string key = it.key().toStdString();
        const bool inForm = std::any_of(specs.begin(), specs.end(),
                                        [&](const SettingSpec &s) { return s.key == key; });
        const bool schedule = std::find(schedules.begin(), schedules.end(), key) != schedules.end();
        if (!inForm && (schedule || sameType))
            out.insert(it.key(), it.value());
    }
    const Settings values = m_form->values();
    for (const SettingSpec &spec : specs) {
        const auto it = values.find(spec.key);
        if (it == values.end())
            continue;
        const QString key = QString::fromStdString(spec.key);
        if (spec.key != "type" && !m_given.contains(key) &&
            sameValue(it->second, spec.defaultValue))
            continue; // left at its default: not written
        if (const std::string *s = std::get_if<std::string>(&it->second))
            out.insert(key, QString::fromStdString(*s));
        else if (const long long *i = std::get_if<long long>(&it->second))
            out.insert(key, static_cast<double>(*i));
        else if (const double *d = std::get_if<double>(&it->second))
            out.insert(key, *d);
        else if (const bool *b = std::get_if<bool>(&it->second))
            out.insert(key, *b);
    }
    if (!m_given.contains(QStringLiteral("type")) && m_type == QLatin1String("paper-section5") &&
        out.size() == 1)
        out.remove(QStringLiteral("type")); // the default plant, as given
    return out;
}

void PlantForm::showSchedules()
{
    QStringList parts;
    const QJsonArray loads = m_given.value(QStringLiteral("load_events")).toArray();
    for (const QJsonValue &v : loads) {
        const QJsonArray a = v.toArray();
        if (a.size() == 2)
            parts << tr("load %1%2 kg at %3 s")
                         .arg(a[1].toDouble() >= 0 ? QStringLiteral("+") : QString())
                         .arg(fmt(a[1].toDouble()))
                         .arg(fmt(a[0].toDouble()));
    }
    const QJsonArray pulses = m_given.value(QStringLiteral("force_pulses")).toArray();
    if (!pulses.isEmpty())
        parts << tr("%n force pulse(s)", nullptr, static_cast<int>(pulses.size()));
    const QJsonObject lateral = m_given.value(QStringLiteral("lateral")).toObject();
    if (!lateral.isEmpty())
        parts << tr("lateral disturbance %1–%2 s")
                     .arg(fmt(lateral.value(QStringLiteral("start")).toDouble()))
                     .arg(fmt(lateral.value(QStringLiteral("end")).toDouble()));
    const bool sma = !plantScheduleKeys(m_type.toStdString()).empty();
    m_schedules->setVisible(sma);
    m_schedules->setText(
        parts.isEmpty()
            ? tr("Disturbances: none (the scenario sets them)")
            : tr("Disturbances (from the scenario): %1").arg(parts.join(QStringLiteral("; "))));
}

} // namespace riasmc::ui
