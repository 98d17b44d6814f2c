#include "ui/device_panel.h"

#include "devices/plugin_loader.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSerialPortInfo>
#include <QSettings>
#include <QSpinBox>
#include <QVBoxLayout>
#include <cmath>
#include <limits>

namespace riasmc::ui {

namespace {

QString q(const std::string &s)
{
    return QString::fromStdString(s);
}

/// Device settings scale what reaches the hardware: they change only by typing (no wheel,
/// no arrow keys, no step buttons), and take effect at Connect.
class TypedSpinBox : public QSpinBox
{
public:
    TypedSpinBox() { setButtonSymbols(QAbstractSpinBox::NoButtons); }

protected:
    StepEnabled stepEnabled() const override { return StepNone; }
};

class TypedDoubleSpinBox : public QDoubleSpinBox
{
public:
    TypedDoubleSpinBox() { setButtonSymbols(QAbstractSpinBox::NoButtons); }

protected:
    StepEnabled stepEnabled() const override { return StepNone; }
};

} // namespace

DevicePanel::DevicePanel(QWidget *parent) : QWidget(parent)
{
    m_backend = new QComboBox;
    m_backend->setObjectName(QStringLiteral("deviceBackend"));
    m_describe = new QLabel;
    m_describe->setWordWrap(true);
    m_formHost = new QWidget;
    m_connect = new QPushButton(tr("Connect"));
    m_connect->setObjectName(QStringLiteral("deviceConnect"));
    m_connect->setToolTip(tr("Configure the device with these settings (outputs stay safe until "
                             "Start)"));
    m_disconnect = new QPushButton(tr("Disconnect"));
    m_disconnect->setObjectName(QStringLiteral("deviceDisconnect"));
    m_state = new QLabel(tr("not connected"));
    m_state->setObjectName(QStringLiteral("deviceState"));
    m_error = new QLabel;
    m_error->setObjectName(QStringLiteral("deviceError"));
    m_error->setWordWrap(true);
    m_error->setStyleSheet(QStringLiteral("color: #b00020;"));
    m_error->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_stats = new QLabel;
    m_stats->setObjectName(QStringLiteral("deviceStats"));
    m_stats->setWordWrap(true);
    m_skipped = new QLabel;
    m_skipped->setWordWrap(true);
    m_skipped->setStyleSheet(QStringLiteral("color: #7a5c00;"));

    auto *top = new QFormLayout;
    top->addRow(tr("Backend"), m_backend);
    auto *buttons = new QHBoxLayout;
    buttons->addWidget(m_connect);
    buttons->addWidget(m_disconnect);
    buttons->addStretch(1);
    auto *status = new QFormLayout;
    status->addRow(tr("State"), m_state);
    status->addRow(tr("Error"), m_error);
    status->addRow(tr("Link, timing"), m_stats);
    auto *layout = new QVBoxLayout(this);
    layout->addLayout(top);
    layout->addWidget(m_describe);
    layout->addWidget(m_formHost);
    layout->addLayout(buttons);
    layout->addLayout(status);
    layout->addWidget(m_skipped);
    layout->addStretch(1);

    connect(m_backend, qOverload<int>(&QComboBox::currentIndexChanged), this, [this](int) {
        buildForm({});
        emit backendChanged(backend());
    });
    connect(m_connect, &QPushButton::clicked, this, &DevicePanel::connectRequested);
    connect(m_disconnect, &QPushButton::clicked, this, &DevicePanel::disconnectRequested);
    setConnection(tr("not connected"), false, false);
}

void DevicePanel::setBackends(const dev::PluginRegistry &registry)
{
    m_registry = &registry;
    const QSignalBlocker block(m_backend);
    m_backend->clear();
    for (const QString &name : registry.backendNames()) {
        const dev::DeviceFactory *f = registry.factory(name);
        m_backend->addItem(name + QStringLiteral(" — ") + q(f->describe().displayName), name);
    }
    QStringList skipped;
    for (const dev::PluginRecord &r : registry.records())
        if (!r.loaded)
            skipped << r.path + QStringLiteral(": ") + r.error;
    m_skipped->setText(
        skipped.isEmpty() ? QString() : tr("Skipped plugins:\n") + skipped.join(QLatin1Char('\n')));
    if (m_backend->count() == 0)
        m_describe->setText(
            tr("No device backends found (searched %1).")
                .arg(dev::PluginRegistry::defaultSearchPath().join(QLatin1Char(':'))));
    buildForm({});
}

void DevicePanel::selectBackend(const QString &name, const dev::Settings &values)
{
    const int i = m_backend->findData(name);
    {
        const QSignalBlocker block(m_backend);
        if (i >= 0)
            m_backend->setCurrentIndex(i);
    }
    buildForm(values);
}

QString DevicePanel::backend() const
{
    return m_backend->currentData().toString();
}

void DevicePanel::buildForm(const dev::Settings &values)
{
    delete m_formHost->layout();
    for (QWidget *w : m_formHost->findChildren<QWidget *>(QString(), Qt::FindDirectChildrenOnly))
        delete w;
    m_fields.clear();
    m_form = new QFormLayout(m_formHost);
    m_form->setContentsMargins(0, 0, 0, 0);
    m_info = dev::DeviceInfo{};
    const dev::DeviceFactory *f = m_registry ? m_registry->factory(backend()) : nullptr;
    if (!f) {
        m_describe->clear();
        return;
    }
    m_info = f->describe();
    m_describe->setText(tr("%1, version %2").arg(q(m_info.displayName), q(m_info.version)));
    for (const dev::SettingSpec &spec : m_info.settings) {
        const auto given = values.find(spec.key);
        const dev::SettingValue value = given != values.end() ? given->second : spec.defaultValue;
        QWidget *field = nullptr;
        switch (spec.type) {
        case dev::SettingSpec::Type::Bool: {
            auto *c = new QCheckBox;
            if (const bool *b = std::get_if<bool>(&value))
                c->setChecked(*b);
            field = c;
            break;
        }
        case dev::SettingSpec::Type::Int: {
            auto *s = new TypedSpinBox;
            s->setRange(spec.hasRange ? static_cast<int>(std::max(spec.min, -2e9)) : -2000000000,
                        spec.hasRange ? static_cast<int>(std::min(spec.max, 2e9)) : 2000000000);
            if (const long long *v = std::get_if<long long>(&value))
                s->setValue(static_cast<int>(*v));
            if (!spec.unit.empty())
                s->setSuffix(QLatin1Char(' ') + q(spec.unit));
            field = s;
            break;
        }
        case dev::SettingSpec::Type::Double: {
            auto *s = new TypedDoubleSpinBox;
            s->setDecimals(6);
            s->setRange(spec.hasRange ? spec.min : -1e12, spec.hasRange ? spec.max : 1e12);
            if (const double *v = std::get_if<double>(&value))
                s->setValue(*v);
            else if (const long long *i = std::get_if<long long>(&value))
                s->setValue(static_cast<double>(*i));
            if (!spec.unit.empty())
                s->setSuffix(QLatin1Char(' ') + q(spec.unit));
            field = s;
            break;
        }
        case dev::SettingSpec::Type::Choice: {
            auto *c = new QComboBox;
            for (const std::string &choice : spec.choices)
                c->addItem(q(choice));
            if (const std::string *v = std::get_if<std::string>(&value))
                c->setCurrentText(q(*v));
            field = c;
            break;
        }
        case dev::SettingSpec::Type::String: {
            QString text;
            if (const std::string *v = std::get_if<std::string>(&value))
                text = q(*v);
            if (isPortSetting(spec)) {
                // The serial ports of this machine, and the last one connected (per backend)
                // when the preset leaves the default.
                auto *c = new QComboBox;
                c->setEditable(true);
                for (const QSerialPortInfo &port : QSerialPortInfo::availablePorts())
                    c->addItem(port.systemLocation(),
                               port.description().isEmpty() ? port.portName() : port.description());
                const QString remembered = lastPort(backend());
                const std::string *def = std::get_if<std::string>(&spec.defaultValue);
                if (!remembered.isEmpty() && def && text == q(*def))
                    text = remembered;
                c->setEditText(text);
                field = c;
                break;
            }
            auto *e = new QLineEdit;
            e->setText(text);
            e->setCursorPosition(0);
            field = e;
            break;
        }
        }
        field->setObjectName(QStringLiteral("device_") + q(spec.key));
        QString tip = q(spec.help);
        if (spec.hasRange)
            tip += (tip.isEmpty() ? QString() : QStringLiteral("\n")) +
                   tr("valid %1 .. %2").arg(spec.min).arg(spec.max);
        field->setToolTip(tip);
        m_form->addRow(q(spec.label.empty() ? spec.key : spec.label), field);
        m_fields[spec.key] = field;
    }
}

dev::Settings DevicePanel::settings() const
{
    dev::Settings out;
    for (const dev::SettingSpec &spec : m_info.settings) {
        const auto it = m_fields.find(spec.key);
        if (it == m_fields.end())
            continue;
        QWidget *w = it->second;
        switch (spec.type) {
        case dev::SettingSpec::Type::Bool:
            out[spec.key] = static_cast<QCheckBox *>(w)->isChecked();
            break;
        case dev::SettingSpec::Type::Int:
            out[spec.key] = static_cast<long long>(static_cast<QSpinBox *>(w)->value());
            break;
        case dev::SettingSpec::Type::Double:
            out[spec.key] = static_cast<QDoubleSpinBox *>(w)->value();
            break;
        case dev::SettingSpec::Type::Choice:
            out[spec.key] = static_cast<QComboBox *>(w)->currentText().toStdString();
            break;
        case dev::SettingSpec::Type::String:
            if (auto *c = qobject_cast<QComboBox *>(w))
                out[spec.key] = c->currentText().toStdString();
            else
                out[spec.key] = static_cast<QLineEdit *>(w)->text().toStdString();
            break;
        }
    }
    return out;
}

bool DevicePanel::isPortSetting(const dev::SettingSpec &spec)
{
    return spec.type == dev::SettingSpec::Type::String && spec.key == "port";
}

QString DevicePanel::lastPort(const QString &backend)
{
    return QSettings().value(QStringLiteral("device/%1/last_port").arg(backend)).toString();
}

void DevicePanel::rememberConnected()
{
    for (const dev::SettingSpec &spec : m_info.settings)
        if (isPortSetting(spec))
            if (const auto *c = qobject_cast<QComboBox *>(m_fields[spec.key]))
                QSettings().setValue(QStringLiteral("device/%1/last_port").arg(backend()),
                                     c->currentText());
}

void DevicePanel::setConnection(const QString &stateText, bool connected, bool running)
{
    m_state->setText(stateText);
    m_connect->setEnabled(!connected);
    m_disconnect->setEnabled(connected && !running);
    m_backend->setEnabled(!connected);
    m_formHost->setEnabled(!connected);
}

void DevicePanel::setError(const QString &message)
{
    m_error->setText(message);
}

void DevicePanel::setStats(const QString &text)
{
    m_stats->setText(text);
}

} // namespace riasmc::ui
