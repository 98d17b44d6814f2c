#pragma once
// Discovery of device backend plugins. Searched, in order: RIASMC_PLUGIN_PATH (':'-separated
// folders), `plugins/` beside the executable, `../lib/riasmc-tuner/plugins` relative to the
// executable, and the install directory. A plugin that fails to load (not a Qt plugin, wrong
// interface IID or version, missing symbol, no factory) is reported and skipped, never fatal;
// of two plugins with the same backend name the first found wins and the other is reported.
//
// Threading: GUI / CLI thread only.

#include "devices/device_plugin.h"

#include <QList>
#include <QString>
#include <QStringList>
#include <memory>

class QPluginLoader;

namespace riasmc::dev {

struct PluginRecord
{
    QString path;
    QString name; ///< backend name (device.type) when loaded
    QString version;
    bool loaded = false;
    QString error; ///< why it was skipped
    DeviceFactory *factory = nullptr;
};

/// A folder only root can write into, on a path only root can change: owned by root, not
/// writable by group or others, and so is every folder above it (the folders a privileged
/// process loads code from).
bool rootOwnedFolder(const QString &folder);
/// A plugin file a privileged process may load from the trusted folder: a regular file
/// owned by root and not writable by group or others; a symbolic link only when it resolves
/// inside folder (to such a file). Empty when it may, else why not.
QString untrustedPluginFile(const QString &file, const QString &folder);

/// When the process runs with privileges (AT_SECURE: setuid, setgid, file capabilities),
/// removes every environment variable that chooses code or where code comes from: all QT_*
/// and QML*_ (QT_PLUGIN_PATH, QT_QPA_PLATFORM_PLUGIN_PATH, QT_QPA_PLATFORM,
/// QT_QPA_PLATFORMTHEME, QT_STYLE_OVERRIDE, QT_IM_MODULE, ...), LD_*, GCONV_PATH, the GTK and
/// GIO module variables. To be called first in main(), before any Qt object exists. Returns
/// the names removed (empty when not privileged).
QStringList clearCodeChoosingEnvironment();

class PluginRegistry
{
public:
    PluginRegistry();
    ~PluginRegistry();
    PluginRegistry(const PluginRegistry &) = delete;
    PluginRegistry &operator=(const PluginRegistry &) = delete;

    /// RIASMC_PLUGIN_PATH, the executable's plugins/ and ../lib/riasmc-tuner/plugins, the
    /// installed folder. When privileged(), the environment is ignored and only folders that
    /// root owns and alone can write (up to /) are kept; scan() then checks every file the
    /// same way (untrustedPluginFile()). The Qt environment (QT_PLUGIN_PATH, QT_QPA_*) is
    /// cleared by main() before Qt starts (clearCodeChoosingEnvironment()).
    static QStringList defaultSearchPath();
    /// True when the process runs with privileges a user's environment must not steer
    /// (setuid, setgid, file capabilities: AT_SECURE).
    static bool privileged();
    /// Scans the folders (default: defaultSearchPath()).
    void scan(const QStringList &folders = defaultSearchPath());
    /// Loads one file; the record says what happened.
    PluginRecord loadFile(const QString &path);

    const QList<PluginRecord> &records() const { return m_records; }
    DeviceFactory *factory(const QString &backendName) const;
    QStringList backendNames() const;

private:
    QList<PluginRecord> m_records;
    std::vector<std::unique_ptr<QPluginLoader>> m_loaders;
};

} // namespace riasmc::dev
