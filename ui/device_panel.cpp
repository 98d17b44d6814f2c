#include "ui/device_panel.h"

#include "devices/ethercat/ec_scan.h"
#include "devices/plugin_loader.h"
#include "ui/named_widget.h"
#include "ui/plant_form.h"
#include "ui/settings_form.h"

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QPointer>
#include <QPushButton>
#include <QSerialPortInfo>
#include <QSettings>
#include <QSpinBox>
#include <QVBoxLayout>
#include <cmath>
#include <limits>
#include <memory>
#include <thread>

namespace riasmc::ui {

namespace {

QString q(const std::string &s)
{
    return QString::fromStdString(s);
}

} // namespace

DevicePanel::DevicePanel(QWidget *parent) : QWidget(parent)
{
    m_backend = new QComboBox;
    m_backend->setObjectName(QStringLiteral("deviceBackend"));
    // The box takes the panel's width; its longest name does not widen the panel.
    m_backend->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
    m_backend->setMinimumContentsLength(12);
    m_describe = new QLabel;
    m_describe->setWordWrap(true);
    m_formHost = new QWidget;
    auto *hostLayout = new QVBoxLayout(m_formHost);
    hostLayout->setContentsMargins(0, 0, 0, 0);
    m_form = new SettingsForm(QStringLiteral("device_"));
    // The serial ports of this machine, and the last one connected (per backend) when the
    // preset leaves the default.
    m_form->setFieldHook(
        [this](const dev::SettingSpec &spec, const dev::SettingValue &value) -> QWidget * {
            if (!isPortSetting(spec))
                return nullptr;
            QString text;
            if (const std::string *v = std::get_if<std::string>(&value))
                text = q(*v);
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
            return c;
        });
    m_plantForm = new PlantForm;
    m_plantForm->setObjectName(QStringLiteral("plantForm"));
    hostLayout->addWidget(m_form);
    hostLayout->addWidget(m_plantForm);
    m_connect = namedButton("deviceConnect", tr("Connect"),
                            tr("Configure the device with these settings (outputs stay safe "
                               "until Start)"));
    m_disconnect = named<QPushButton>("deviceDisconnect", tr("Disconnect"));
    m_scan = namedButton("deviceScanBus", tr("Scan bus"),
                         tr("List the EtherCAT slaves with these transport settings (takes the "
                            "segment to PREOP and back to INIT; nothing is driven)"));
    m_scanReport = new QPlainTextEdit;
    m_scanReport->setObjectName(QStringLiteral("deviceScanReport"));
    m_scanReport->setReadOnly(true);
    m_scanReport->setLineWrapMode(QPlainTextEdit::NoWrap);
    m_scanReport->setFocusPolicy(Qt::ClickFocus);
    m_scanReport->hide();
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

    // The backend's box on a row of its own, over the whole width: beside a label its
    // names ("ethercat — EtherCAT (EK1100 + EL4102 + EL3102)") were cut off even at 1600x1000.
    auto *top = new QVBoxLayout;
    auto *backendLabel = new QLabel(tr("Backend"));
    backendLabel->setBuddy(m_backend);
    top->addWidget(backendLabel);
    top->addWidget(m_backend);
    auto *buttons = new QHBoxLayout;
    buttons->addWidget(m_connect);
    buttons->addWidget(m_disconnect);
    buttons->addWidget(m_scan);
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
    layout->addWidget(m_scanReport, 1);
    layout->addWidget(m_skipped);
    layout->addStretch(1);

    connect(m_backend, qOverload<int>(&QComboBox::currentIndexChanged), this, [this](int) {
        buildForm({});
        m_scanReport->clear();
        m_scanReport->hide();
        updateScanButton();
        emit backendChanged(backend());
    });
    connect(m_scan, &QPushButton::clicked, this, &DevicePanel::scanBus);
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

void DevicePanel::selectBackend(const QString &name, const dev::Settings &values,
                                const QJsonObject &plant)
{
    const int i = m_backend->findData(name);
    {
        const QSignalBlocker block(m_backend);
        if (i >= 0)
            m_backend->setCurrentIndex(i);
    }
    buildForm(values, plant);
}

QString DevicePanel::backend() const
{
    return m_backend->currentData().toString();
}

void DevicePanel::buildForm(const dev::Settings &values, const QJsonObject &plant)
{
    if (m_scan)
        updateScanButton();
    m_info = dev::DeviceInfo{};
    const dev::DeviceFactory *f = m_registry ? m_registry->factory(backend()) : nullptr;
    if (!f) {
        m_describe->clear();
        m_form->build({}, {});
        m_plantForm->clear();
        m_plantForm->hide();
        return;
    }
    m_info = f->describe();
    m_describe->setText(tr("%1, version %2").arg(q(m_info.displayName), q(m_info.version)));
    // A backend that simulates a plant takes the plant typed, not as a setting: the plant's
    // section has a form of its own, from the plant's schema.
    if (m_info.simulatesPlant)
        m_plantForm->setPlant(
            !plant.isEmpty() ? plant
                             : QJsonObject{{QStringLiteral("type"),
                                            QString::fromUtf8(plantTypeName(PlantConfig{}.type))}});
    else
        m_plantForm->clear(); // no hidden fields of another backend's plant
    m_plantForm->setVisible(m_info.simulatesPlant);
    m_form->build(m_info.settings, values);
}

dev::Settings DevicePanel::settings() const
{
    return m_form->values();
}

std::optional<QJsonObject> DevicePanel::plant() const
{
    if (!m_info.simulatesPlant)
        return std::nullopt;
    return m_plantForm->plant();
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
            if (const auto *c = qobject_cast<QComboBox *>(m_form->field(spec.key)))
                QSettings().setValue(QStringLiteral("device/%1/last_port").arg(backend()),
                                     c->currentText());
}

void DevicePanel::updateScanButton()
{
    m_scan->setVisible(backend() == QLatin1String("ethercat"));
    m_scan->setEnabled(!m_connected && !m_scanning);
}

void DevicePanel::scanBus()
{
    if (m_connected || m_scanning || backend() != QLatin1String("ethercat"))
        return;
    dev::Settings checked;
    if (const dev::Result v = dev::Device::validateSettings(m_info, settings(), &checked); !v) {
        setError(q(v.message));
        return;
    }
    m_scanning = true;
    updateScanButton();
    m_scanReport->show();
    m_scanReport->setPlainText(tr("Scanning the bus…"));
    // The scan blocks for a second or so: off the GUI thread (the E-STOP stays live).
    QPointer<DevicePanel> self(this);
    std::thread([self, checked] {
        auto report = std::make_shared<ec::EcBusReport>();
        const dev::Result r = ec::scanBus(checked, report.get());
        QMetaObject::invokeMethod(
            qApp,
            [self, r, report] {
                if (!self)
                    return;
                self->m_scanning = false;
                self->updateScanButton();
                self->m_scanReport->setPlainText(r ? q(ec::toText(*report))
                                                   : tr("Scan failed: %1").arg(q(r.message)));
                self->setError(r ? QString() : q(r.message));
                emit self->scanFinished(r.ok);
            },
            Qt::QueuedConnection);
    }).detach();
}

void DevicePanel::setConnection(const QString &stateText, bool connected, bool running)
{
    m_connected = connected;
    updateScanButton();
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
