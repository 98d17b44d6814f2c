#include "app/commands_sma.h"

#include "app/commands.h"

#include <QTextStream>

namespace riasmc::app {

int commandIdentify(const QStringList &)
{
    QTextStream(stderr) << "riasmc-tuner: identify is not implemented yet\n";
    return kExitUsage;
}

int commandCompare(const QStringList &)
{
    QTextStream(stderr) << "riasmc-tuner: compare is not implemented yet\n";
    return kExitUsage;
}

} // namespace riasmc::app
