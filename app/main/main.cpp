// riasmc-tuner: the GUI, the headless runner and the command line.

#include "app/commands.h"
#include "app/file_names.h"
#include "devices/plugin_loader.h"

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
    // With file capabilities or setuid (AT_SECURE) no environment variable may choose code:
    // Qt's plugin and platform variables are cleared before Qt starts.
    riasmc::dev::clearCodeChoosingEnvironment();
    riasmc::app::installEarlyStopHandlers(); // run: a signal from the first instant is exit 4
    if (qEnvironmentVariableIsEmpty("XDG_RUNTIME_DIR")) {
        // Qt wants a private runtime folder; make the one it would default to, quietly.
        const QByteArray dir =
            QDir::tempPath().toUtf8() + "/runtime-" + QByteArray::number(getuid());
        ::mkdir(dir.constData(), 0700);
        qputenv("XDG_RUNTIME_DIR", dir);
    }
    // The arguments as given (the one option parser, core/option_set.h, reads
    // "--opt=value" as "--opt value" for every command and the GUI).
    QStringList args;
    for (int i = 1; i < argc; ++i)
        args << riasmc::app::argumentString(QByteArray(argv[i])); // bytes kept (file_names.h)
#if RIASMC_HAVE_GUI
    // No command (or --gui, --gui-available, --screenshot): the GUI, on the real display.
    if (riasmc::ui::isGuiCommand(args)) {
        riasmc::app::releaseEarlyStopHandlers();
        return riasmc::ui::guiMain(argc, argv, args);
    }
#endif
    const auto run = [&] { // with the application object made
        QCoreApplication::setApplicationName(QStringLiteral("riasmc-tuner"));
        QCoreApplication::setOrganizationName(QStringLiteral("riasmc"));
        return riasmc::app::runCommandLine(args);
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
