// riasmc-tuner: the GUI, the headless runner and the command line.

#include "app/commands.h"
#include "core/cli_args.h"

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
    // Headless commands render plots with QPainter: they need fonts, not a display.
    if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM"))
        qputenv("QT_QPA_PLATFORM", "offscreen");
    QGuiApplication app(argc, argv);
    QGuiApplication::setApplicationName(QStringLiteral("riasmc-tuner"));
    QGuiApplication::setOrganizationName(QStringLiteral("riasmc"));
    args = QGuiApplication::arguments();
    args.removeFirst();
    args = splitArgs(args);
    return riasmc::app::runCommandLine(args);
}
