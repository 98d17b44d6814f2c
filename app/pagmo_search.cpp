#include "app/pagmo_search.h"

#include "devices/plugin_loader.h"

#include <QDir>
#include <QFileInfo>
#include <QString>
#include <QStringList>
#include <dlfcn.h>
#include <unistd.h>

#ifndef RIASMC_INSTALL_LIB_DIR
#define RIASMC_INSTALL_LIB_DIR "/usr/local/lib/riasmc-tuner"
#endif

namespace riasmc::app {

namespace {

using SearchFn = void (*)(const PagmoSearch *);

QStringList moduleFolders()
{
    QStringList folders;
    char exe[4096];
    const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n > 0) {
        const QString dir = QFileInfo(QString::fromLocal8Bit(exe, static_cast<int>(n))).path();
        folders << dir << QDir::cleanPath(dir + QStringLiteral("/../lib/riasmc-tuner"));
    }
    folders << QStringLiteral(RIASMC_INSTALL_LIB_DIR);
    folders.removeDuplicates();
    if (dev::PluginRegistry::privileged()) {
        QStringList trusted;
        for (const QString &f : folders)
            if (dev::rootOwnedFolder(f))
                trusted << f;
        folders = trusted;
    }
    return folders;
}

SearchFn resolve(std::string *error)
{
    static SearchFn fn = nullptr;
    if (fn)
        return fn;
    std::string tried;
    const QStringList folders = moduleFolders();
    for (const QString &folder : folders) {
        const QString path = folder + QStringLiteral("/riasmc_pagmo.so");
        if (!QFileInfo::exists(path))
            continue;
        void *handle = ::dlopen(path.toLocal8Bit().constData(), RTLD_NOW | RTLD_LOCAL);
        if (!handle) {
            tried += std::string("; ") + ::dlerror();
            continue;
        }
        fn = reinterpret_cast<SearchFn>(::dlsym(handle, "riasmc_pagmo_search"));
        if (fn)
            return fn;
        tried += "; " + path.toStdString() + ": no riasmc_pagmo_search";
    }
    if (error)
        *error =
            "the search module riasmc_pagmo.so (pagmo2: nsga2, cmaes, moead) was not found in " +
            folders.join(QLatin1Char(':')).toStdString() + tried +
            ": reinstall riasmc-tuner, or use --method lhs";
    return nullptr;
}

} // namespace

bool runPagmoSearch(const PagmoSearch &search, std::string *error)
{
    const SearchFn fn = resolve(error);
    if (!fn)
        return false;
    fn(&search);
    return true;
}

} // namespace riasmc::app
