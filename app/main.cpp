// riasmc-tuner: the GUI, the headless runner and the command line.

#include "app/commands.h"

#if RIASMC_HAVE_GUI
#include "ui/gui_main.h"
#endif

#include <QDir>
#include <QGuiApplication>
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
    QStringList args;
    for (int i = 1; i < argc; ++i)
        args << QString::fromLocal8Bit(argv[i]);
#if RIASMC_HAVE_GUI
    // No command (or --gui, --gui-available, --screenshot): the GUI, on the real display.
    if (riasmc::ui::isGuiCommand(args))
        return riasmc::ui::guiMain(argc, argv, args);
#endif
    // Headless commands render plots with QPainter: they need fonts, not a display.
    if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM"))
        qputenv("QT_QPA_PLATFORM", "offscreen");
    QGuiApplication app(argc, argv);
    QGuiApplication::setApplicationName(QStringLiteral("riasmc-tuner"));
    QGuiApplication::setOrganizationName(QStringLiteral("riasmc"));
    args = QGuiApplication::arguments();
    args.removeFirst();
    return riasmc::app::runCommandLine(args);
}
