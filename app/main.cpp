// riasmc-tuner: the GUI, the headless runner and the command line.

#include "app/commands.h"

#include <QGuiApplication>
#include <cstdlib>

int main(int argc, char **argv)
{
    // Headless commands render plots with QPainter: they need fonts, not a display.
    if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM"))
        qputenv("QT_QPA_PLATFORM", "offscreen");
    QGuiApplication app(argc, argv);
    QGuiApplication::setApplicationName(QStringLiteral("riasmc-tuner"));
    QGuiApplication::setOrganizationName(QStringLiteral("riasmc"));
    QStringList args = QGuiApplication::arguments();
    args.removeFirst();
    return riasmc::app::runCommandLine(args);
}
