// A Qt platform plugin ("planted") that a user could put in QT_PLUGIN_PATH or
// QT_QPA_PLATFORM_PLUGIN_PATH: loading it is running its code, which leaves a file
// PLUGIN.so.loaded beside it. plugin_path_secure_test.sh checks that a privileged
// riasmc-tuner never loads it.
#include <QObject>
#include <cstdio>
#include <dlfcn.h>
#include <string>

namespace {

__attribute__((constructor)) void markLoaded()
{
    Dl_info info{};
    if (::dladdr(reinterpret_cast<void *>(&markLoaded), &info) == 0 || !info.dli_fname)
        return;
    if (std::FILE *f = std::fopen((std::string(info.dli_fname) + ".loaded").c_str(), "w"))
        std::fclose(f);
}

} // namespace

class PlantedPlatformPlugin : public QObject
{
    Q_OBJECT
    Q_PLUGIN_METADATA(IID "org.qt-project.Qt.QPA.QPlatformIntegrationFactoryInterface.5.3" FILE
                          "platform_plugin.json")
};

#include "platform_plugin.moc"
