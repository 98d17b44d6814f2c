// riasmc-tuner: the GUI, the headless runner and the command line.

#include "app/commands.h"

#include <QDir>
#include <QGuiApplication>
#include <cstdlib>
#include <sys/stat.h>
#include <unistd.h>

int main(int argc, char **argv)
{
    // Headless commands render plots with QPainter: they need fonts, not a display.
    if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM"))
        qputenv("QT_QPA_PLATFORM", "offscreen");
    if (qEnvironmentVariableIsEmpty("XDG_RUNTIME_DIR")) {
        // Qt wants a private runtime folder; make the one it would default to, quietly.
        const QByteArray dir =
            QDir::tempPath().toUtf8() + "/runtime-" + QByteArray::number(getuid());
        ::mkdir(dir.constData(), 0700);
        qputenv("XDG_RUNTIME_DIR", dir);
    }
    QGuiApplication app(argc, argv);
    QGuiApplication::setApplicationName(QStringLiteral("riasmc-tuner"));
    QGuiApplication::setOrganizationName(QStringLiteral("riasmc"));
    QStringList args = QGuiApplication::arguments();
    args.removeFirst();
    return riasmc::app::runCommandLine(args);
}
