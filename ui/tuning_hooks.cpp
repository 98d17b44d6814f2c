// The Tuning tab's hooks into the main window, through its public interface only: the main
// window adds the tab and calls connectTuningPanel() (one line each).
#include "app/run_session.h"
#include "ui/dashboard.h"
#include "ui/device_panel.h"
#include "ui/main_window.h"
#include "ui/param_editor.h"
#include "ui/series_store.h"
#include "ui/tuning_panel.h"

#include <QTabWidget>

namespace riasmc::ui {

void connectTuningPanel(MainWindow &w, TuningPanel &panel)
{
    TuningPanel::Hooks hooks;
    // A search takes every core but one: never beside a hardware device, whose control loop
    // must keep its timing (connected counts: Start is one click away).
    hooks.refusal = [&w]() -> QString {
        app::RunSession *session = w.session();
        if (!session || session->config().deviceType == QLatin1String("sim"))
            return QString();
        return QObject::tr("a hardware device (%1) is connected: disconnect it first (the search "
                           "would compete with its control loop)")
            .arg(session->config().deviceType);
    };
    auto toParameters = [&w] {
        if (auto *tabs = w.findChild<QTabWidget *>(QStringLiteral("sideTabs")))
            tabs->setCurrentIndex(0); // the Parameters tab, where Apply is
        return w.controllerType().startsWith(QLatin1String("riasmc"))
                   ? QString()
                   : QObject::tr("the controller is %1: choose RIASMC for the set to run")
                         .arg(w.controllerType());
    };
    hooks.loadJson = [&w, toParameters](const QJsonObject &controller,
                                        ParamValues *edited) -> QString {
        QString why;
        if (!w.paramEditor()->loadJson(controller, &why))
            return why;
        if (edited)
            *edited = w.paramEditor()->editedValues().value_or(w.paramEditor()->appliedValues());
        return toParameters();
    };
    hooks.loadValues = [&w, toParameters](const ParamValues &values) -> QString {
        w.paramEditor()->loadValues(values);
        return toParameters();
    };
    hooks.overlay = [&w](const QString &name, std::unique_ptr<SeriesStore> store) {
        w.dashboard()->addOverlay(name, std::move(store));
    };
    panel.setHooks(std::move(hooks));
}

} // namespace riasmc::ui
