#pragma once
// The device panel: the backends the plugins provide (and the plugins that were skipped,
// with why), a settings form built from the selected backend's schema (SettingSpec: a check
// box, a spin box, a line edit or a choice, with its unit, range and help), Connect and
// Disconnect, and the device's state, last error, lost frames and timing.
//
// The panel holds no device: its owner (the main window) hands its settings to the
// app::RunController when the user connects, and reports state and statistics back here.
//
// Threading: GUI thread only.

#include "devices/device.h"

#include <QString>
#include <QWidget>
#include <map>

class QComboBox;
class QFormLayout;
class QLabel;
class QPushButton;

namespace riasmc::dev {
class PluginRegistry;
}

namespace riasmc::ui {

class DevicePanel : public QWidget
{
    Q_OBJECT
public:
    explicit DevicePanel(QWidget *parent = nullptr);

    /// Fills the backend list from the registry (loaded backends; skipped plugins listed).
    void setBackends(const dev::PluginRegistry &registry);
    /// Selects a backend and fills its form with the given values (others: defaults).
    void selectBackend(const QString &name, const dev::Settings &values);
    QString backend() const;
    /// The form's values (every key of the schema).
    dev::Settings settings() const;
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

signals:
    void connectRequested();
    void disconnectRequested();
    void backendChanged(const QString &name);

private:
    static bool isPortSetting(const dev::SettingSpec &spec);
    void buildForm(const dev::Settings &values);

    const dev::PluginRegistry *m_registry = nullptr;
    dev::DeviceInfo m_info;
    QComboBox *m_backend;
    QWidget *m_formHost;
    QFormLayout *m_form = nullptr;
    std::map<std::string, QWidget *> m_fields;
    QLabel *m_describe, *m_state, *m_error, *m_stats, *m_skipped;
    QPushButton *m_connect, *m_disconnect;
};

} // namespace riasmc::ui
