#include "devices/plugin_loader.h"

#include <algorithm>

#include <QCoreApplication>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonObject>
#include <QPluginLoader>

#include <cstdlib>
#include <string>
#include <sys/auxv.h>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

#ifndef RIASMC_INSTALL_PLUGIN_DIR
#define RIASMC_INSTALL_PLUGIN_DIR "/usr/local/lib/riasmc-tuner/plugins"
#endif

namespace riasmc::dev {

PluginRegistry::PluginRegistry() = default;

// Factories live in the plugins, and devices created from them may outlive the registry in
// static teardown order: the libraries stay loaded until the process ends. Destroying a
// QPluginLoader does not unload its library (only unload() does), so the loaders are freed.
PluginRegistry::~PluginRegistry() = default;

bool PluginRegistry::privileged()
{
    // AT_SECURE: the kernel ran this process setuid, setgid or with file capabilities
    // (setcap cap_net_raw+ep for the EtherCAT raw transport).
    return ::getauxval(AT_SECURE) != 0;
}

QStringList clearCodeChoosingEnvironment()
{
    QStringList removed;
    if (!PluginRegistry::privileged())
        return removed;
    static const char *const kPrefixes[] = {"QT_", "QML", "LD_"};
    static const char *const kNames[] = {
        "GCONV_PATH",        "GTK_MODULES",       "GTK3_MODULES",           "GTK_PATH",
        "GIO_MODULE_DIR",    "GIO_EXTRA_MODULES", "GDK_PIXBUF_MODULE_FILE", "GDK_PIXBUF_MODULEDIR",
        "RIASMC_PLUGIN_PATH"};
    std::vector<std::string> names;
    for (char **e = environ; e && *e; ++e) {
        const std::string entry(*e);
        const std::string name = entry.substr(0, entry.find('='));
        bool drop = false;
        for (const char *p : kPrefixes)
            drop = drop || name.rfind(p, 0) == 0;
        for (const char *n : kNames)
            drop = drop || name == n;
        if (drop)
            names.push_back(name);
    }
    for (const std::string &n : names) {
        ::unsetenv(n.c_str());
        removed << QString::fromStdString(n);
    }
    return removed;
}

bool rootOwnedFolder(const QString &folder)
{
    QString path = QDir::cleanPath(QFileInfo(folder).absoluteFilePath());
    for (;;) {
        struct stat st
        {
        };
        if (::lstat(path.toLocal8Bit().constData(), &st) != 0 || !S_ISDIR(st.st_mode) ||
            st.st_uid != 0 || (st.st_mode & (S_IWGRP | S_IWOTH)) != 0)
            return false;
        if (path == QLatin1String("/"))
            return true;
        path = QFileInfo(path).path();
    }
}

QString untrustedPluginFile(const QString &file, const QString &folder)
{
    const QByteArray name = QFile::encodeName(file);
    struct stat st
    {
    };
    if (::lstat(name.constData(), &st) != 0)
        return QStringLiteral("cannot be examined");
    if (S_ISLNK(st.st_mode)) {
        const QString target = QFileInfo(file).canonicalFilePath();
        const QString root = QFileInfo(folder).canonicalFilePath() + QLatin1Char('/');
        if (target.isEmpty() || !target.startsWith(root))
            return QStringLiteral("a symbolic link out of the trusted folder ") + folder;
        if (::stat(name.constData(), &st) != 0)
            return QStringLiteral("cannot be examined");
    }
    if (!S_ISREG(st.st_mode))
        return QStringLiteral("not a regular file");
    if (st.st_uid != 0)
        return QStringLiteral("owned by uid %1, not root").arg(st.st_uid);
    if ((st.st_mode & (S_IWGRP | S_IWOTH)) != 0)
        return QStringLiteral("writable by group or others");
    return {};
}

QStringList PluginRegistry::defaultSearchPath()
{
    QStringList folders;
    const bool secure = privileged();
    // With privileges from setuid or file capabilities, a user's environment must not choose
    // the code that runs with them: RIASMC_PLUGIN_PATH is ignored, and only root-owned
    // installed folders are searched.
    if (!secure) {
        const QString env = qEnvironmentVariable("RIASMC_PLUGIN_PATH");
        for (const QString &f : env.split(QLatin1Char(':'), Qt::SkipEmptyParts))
            folders << f;
    }
    const QString exe = QCoreApplication::applicationDirPath();
    if (!exe.isEmpty()) {
        folders << exe + QStringLiteral("/plugins");
        folders << QDir::cleanPath(exe + QStringLiteral("/../lib/riasmc-tuner/plugins"));
    }
    folders << QStringLiteral(RIASMC_INSTALL_PLUGIN_DIR);
    folders.removeDuplicates();
    if (secure)
        folders.erase(std::remove_if(folders.begin(), folders.end(),
                                     [](const QString &f) { return !rootOwnedFolder(f); }),
                      folders.end());
    return folders;
}

PluginRecord PluginRegistry::loadFile(const QString &path)
{
    PluginRecord rec;
    rec.path = path;
    auto loader = std::make_unique<QPluginLoader>(path);
    // Resolve every symbol at load time: a missing one is a clean load error, not a crash later.
    loader->setLoadHints(QLibrary::ResolveAllSymbolsHint);
    const QJsonObject meta = loader->metaData();
    if (meta.isEmpty()) {
        // Not a Qt plugin at all (or unreadable): load() says why.
        if (!loader->load())
            rec.error = QStringLiteral("not loadable: ") + loader->errorString();
        else
            rec.error = QStringLiteral("not a Qt plugin (no plugin metadata)");
        loader->unload();
        return rec;
    }
    const QString iid = meta.value(QStringLiteral("IID")).toString();
    const QJsonObject data = meta.value(QStringLiteral("MetaData")).toObject();
    rec.name = data.value(QStringLiteral("name")).toString();
    rec.version = data.value(QStringLiteral("version")).toString();
    if (iid != QLatin1String(RIASMC_DEVICE_FACTORY_IID)) {
        rec.error = QStringLiteral("wrong interface: IID '") + iid +
                    QStringLiteral("', expected '") + QStringLiteral(RIASMC_DEVICE_FACTORY_IID) +
                    QLatin1Char('\'');
        return rec;
    }
    QObject *instance = loader->instance();
    if (!instance) {
        rec.error = QStringLiteral("failed to load: ") + loader->errorString();
        return rec;
    }
    auto *factory = qobject_cast<DeviceFactory *>(instance);
    if (!factory) {
        rec.error =
            QStringLiteral("the plugin object does not implement riasmc::dev::DeviceFactory");
        loader->unload();
        return rec;
    }
    const DeviceInfo info = factory->describe();
    rec.name = QString::fromStdString(info.name);
    rec.version = QString::fromStdString(info.version);
    rec.loaded = true;
    rec.factory = factory;
    m_loaders.push_back(std::move(loader));
    return rec;
}

void PluginRegistry::scan(const QStringList &folders)
{
    for (const QString &folder : folders) {
        const QDir dir(folder);
        if (!dir.exists())
            continue;
        for (const QFileInfo &file :
             dir.entryInfoList({QStringLiteral("*.so")}, QDir::Files, QDir::Name)) {
            const QString path = file.canonicalFilePath();
            if (privileged()) {
                // With privileges a plugin file is checked like its folder: a world-writable
                // file, another user's, or a link out of the folder is not loaded.
                const QString why = untrustedPluginFile(file.absoluteFilePath(), folder);
                if (!why.isEmpty()) {
                    PluginRecord rec;
                    rec.path = file.absoluteFilePath();
                    rec.error = QStringLiteral("not loaded with privileges: ") + why;
                    m_records << rec;
                    continue;
                }
            }
            bool seen = false;
            for (const PluginRecord &r : m_records)
                seen = seen || r.path == path;
            if (seen)
                continue;
            PluginRecord rec = loadFile(path);
            if (rec.loaded && factory(rec.name)) {
                rec.loaded = false;
                rec.factory = nullptr;
                rec.error = QStringLiteral("backend '") + rec.name +
                            QStringLiteral("' already provided by another plugin");
            }
            m_records << rec;
        }
    }
}

DeviceFactory *PluginRegistry::factory(const QString &backendName) const
{
    for (const PluginRecord &r : m_records)
        if (r.loaded && r.name == backendName)
            return r.factory;
    return nullptr;
}

QStringList PluginRegistry::backendNames() const
{
    QStringList names;
    for (const PluginRecord &r : m_records)
        if (r.loaded)
            names << r.name;
    return names;
}

} // namespace riasmc::dev
