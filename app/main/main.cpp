// riasmc-tuner: the GUI, the headless runner and the command line.

#include "app/commands.h"
#include "core/cli_args.h"

#if RIASMC_HAVE_GUI
#include "ui/gui_main.h"
#endif

#include <QDir>
#include <QGuiApplication>
#include <algorithm>
#include <cstdlib>
#include <sys/stat.h>
#include <unistd.h>

int main(int argc, char **argv)
{
    if (qEnvironmentVariableIsEmpty("XDG_RUNTIME_DIR")) {
        // Qt wants a private runtime folder; make the one it would default to, quietly.
        const QByteArray dir =
            QDir::tempPath().toUtf8() + "/runtime-" + QByteArray::number(getuid());
        ::mkdir(dir.constData(), 0700);
        qputenv("XDG_RUNTIME_DIR", dir);
    }
    // "--opt=value" is "--opt value" for every command and the GUI.
    const auto splitArgs = [](const QStringList &in) {
        std::vector<std::string> v;
        for (const QString &a : in)
            v.push_back(a.toStdString());
        QStringList result;
        for (const std::string &a : riasmc::cli::splitAssignments(v))
            result << QString::fromStdString(a);
        return result;
    };
    QStringList args;
    for (int i = 1; i < argc; ++i)
        args << QString::fromLocal8Bit(argv[i]);
    args = splitArgs(args);
#if RIASMC_HAVE_GUI
    // No command (or --gui, --gui-available, --screenshot): the GUI, on the real display.
    if (riasmc::ui::isGuiCommand(args))
        return riasmc::ui::guiMain(argc, argv, args);
#endif
    const auto run = [&] { // with the application object made
        QCoreApplication::setApplicationName(QStringLiteral("riasmc-tuner"));
        QCoreApplication::setOrganizationName(QStringLiteral("riasmc"));
        QStringList appArgs = QCoreApplication::arguments();
        appArgs.removeFirst();
        return riasmc::app::runCommandLine(splitArgs(appArgs));
    };
    // A run that renders no plot needs no fonts: a QGuiApplication's font database alone
    // (loaded, and torn down again at exit) takes as long as some 15 000 steps of the loop.
    const bool rendersNothing = !args.isEmpty() && args.first() == QLatin1String("run") &&
                                std::none_of(args.begin(), args.end(), [](const QString &a) {
                                    return a.startsWith(QLatin1String("--plot"));
                                });
    if (rendersNothing) {
        QCoreApplication app(argc, argv);
        return run();
    }
    // Headless commands render plots with QPainter: they need fonts, not a display.
    if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM"))
        qputenv("QT_QPA_PLATFORM", "offscreen");
    QGuiApplication app(argc, argv);
    return run();
}
