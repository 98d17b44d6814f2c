#pragma once
// The device panel: the backends the plugins provide (and the plugins that were skipped,
// with why), a settings form built from the selected backend's schema (SettingSpec rendered
// by ui/settings_form.h: a check box, a spin box, a line edit or a choice, with its unit,
// range and help), for the simulated plant the plant's form (ui/plant_form.h, from the
// plant's schema, rendered the same way), Connect and Disconnect, and the device's state,
// last error, lost frames and timing.
//
// The panel holds no device: its owner (the main window) hands its settings to the
// app::RunController when the user connects, and reports state and statistics back here.
//
// Threading: GUI thread only.

#include "devices/device.h"

#include <QJsonObject>
#include <QString>
#include <QWidget>
#include <map>
#include <optional>

class QComboBox;
class QLabel;
class QPushButton;
class QPlainTextEdit;

namespace riasmc::dev {
class PluginRegistry;
}

namespace riasmc::ui {

class PlantForm;
class SettingsForm;

class DevicePanel : public QWidget
{
    Q_OBJECT
public:
    explicit DevicePanel(QWidget *parent = nullptr);

    /// Fills the backend list from the registry (loaded backends; skipped plugins listed).
    void setBackends(const dev::PluginRegistry &registry);
    /// Selects a backend and fills its form with the given values (others: defaults); for a
    /// backend that simulates a plant, the plant's form with the preset's plant section.
    void selectBackend(const QString &name, const dev::Settings &values,
                       const QJsonObject &plant = QJsonObject());
    QString backend() const;
    /// The form's values (every key of the schema).
    dev::Settings settings() const;
    /// The plant's section as the plant's form has it; nullopt unless the backend simulates a
    /// plant (DeviceInfo::simulatesPlant).
    std::optional<QJsonObject> plant() const;
    /// The schema of the selected backend.
    const dev::DeviceInfo &description() const { return m_info; }

    /// connected: a device is configured (Disconnect enabled, form locked).
    void setConnection(const QString &stateText, bool connected, bool running);
    void setError(const QString &message);
    void setStats(const QString &text);
    /// Remembers the serial port of the form as the backend's last one (after a connect).
    void rememberConnected();
    /// The last serial port connected with backend (QSettings), or empty.
    static QString lastPort(const QString &backend);
    /// EtherCAT: scans the bus with the form's transport settings (as `riasmc-tuner ethercat
    /// scan`) on a worker thread and shows the report; only while not connected. Emits
    /// scanFinished(ok) on the GUI thread.
    void scanBus();
    bool scanning() const { return m_scanning; }

signals:
    void connectRequested();
    void disconnectRequested();
    void backendChanged(const QString &name);
    void scanFinished(bool ok);

private:
    static bool isPortSetting(const dev::SettingSpec &spec);
    void buildForm(const dev::Settings &values, const QJsonObject &plant = QJsonObject());

    const dev::PluginRegistry *m_registry = nullptr;
    dev::DeviceInfo m_info;
    QComboBox *m_backend;
    QWidget *m_formHost;
    SettingsForm *m_form = nullptr;
    PlantForm *m_plantForm = nullptr;
    QLabel *m_describe, *m_state, *m_error, *m_stats, *m_skipped;
    QPushButton *m_connect, *m_disconnect;
    QPushButton *m_scan = nullptr;
    QPlainTextEdit *m_scanReport = nullptr;
    bool m_scanning = false;
    bool m_connected = false;
    void updateScanButton();
};

} // namespace riasmc::ui
