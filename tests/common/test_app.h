#pragma once
// The test application's identity: QStandardPaths and QSettings in test mode under the
// test's own name, and the plugin path with the fake backend (tests/devices) where a test
// needs it.
#include <QByteArray>
#include <QCoreApplication>
#include <QStandardPaths>
#include <QString>

namespace riasmc::test {

/// Test mode for QStandardPaths and QSettings under testName; with fakePluginDir, that
/// folder beside the built-in plugins (RIASMC_PLUGIN_PATH).
inline void initTestApp(const char *testName, const char *fakePluginDir = nullptr)
{
    QStandardPaths::setTestModeEnabled(true);
    QCoreApplication::setOrganizationName(QStringLiteral("riasmc-test"));
    QCoreApplication::setApplicationName(QLatin1String(testName));
    if (fakePluginDir) {
        const QByteArray path = qgetenv("RIASMC_PLUGIN_PATH");
        qputenv("RIASMC_PLUGIN_PATH",
                (path.isEmpty() ? QByteArray() : path + ':') + QByteArray(fakePluginDir));
    }
}

} // namespace riasmc::test
