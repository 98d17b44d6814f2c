// The Tuning tab's hooks into the main window, through its public interface only: the main
// window adds the tab and calls connectTuningPanel() (one line each); and the side panel's
// width while the tab is shown (fitSplitterToTuningTab).
#include "app/run_session.h"
#include "ui/dashboard.h"
#include "ui/device_panel.h"
#include "ui/main_window.h"
#include "ui/param_editor.h"
#include "ui/series_store.h"
#include "ui/tuning_panel.h"

#include <QSplitter>
#include <QTabWidget>
#include <algorithm>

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
        // The Parameters tab, where Apply is, shows the RIASMC's form only while the RIASMC
        // is the controller; otherwise the Tuning tab stays, with the note saying what to do.
        if (!w.controllerType().startsWith(QLatin1String("riasmc")))
            return QObject::tr("the controller is %1: choose RIASMC under Controller to see the "
                               "set and apply it")
                .arg(w.controllerType());
        if (auto *tabs = w.findChild<QTabWidget *>(QStringLiteral("sideTabs")))
            tabs->setCurrentIndex(0);
        return QString();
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
    // The search's points overlaid, each once; a new search removes the last one's (null).
    hooks.overlay = [&w](const QString &name, std::unique_ptr<SeriesStore> store) {
        const QString group = QStringLiteral("tuning");
        if (!store)
            w.dashboard()->removeOverlays(group);
        else if (!w.dashboard()->overlayNames().contains(name))
            w.dashboard()->addOverlay(name, std::move(store), {}, group);
    };
    panel.setHooks(std::move(hooks));
}

void fitSplitterToTuningTab(QSplitter &splitter, const QTabWidget &tabs, const TuningPanel &panel,
                            QList<int> &before)
{
    const QList<int> sizes = splitter.sizes();
    if (sizes.size() != 2)
        return;
    const int total = sizes[0] + sizes[1];
    auto restore = [&] {
        // The side panel's own width back (in pixels: the window may have been resized).
        if (before.size() == 2) {
            const int side = std::min(before[1], total);
            splitter.setSizes({total - side, side});
        }
        before.clear();
    };
    if (tabs.currentWidget() != &panel) {
        restore();
        return;
    }
    // The plots' width below which titles, legends and tick labels are cut (two columns: the
    // width they have on the other tabs at 1024 px).
    constexpr int kPlotsWidth = 600;
    // The side panel around the tab's page: its margins and the tab widget's frame.
    QWidget *side = splitter.widget(1);
    const int frame = side->width() - tabs.width() + 12;
    const int sideBySide = panel.sideBySideWidth() + frame;
    if (total <= 0)
        return;
    if (total - sideBySide < kPlotsWidth) {
        restore(); // too narrow for both: the tab's panes are pages, the plots keep their width
        return;
    }
    // About 62 % of the width, at most 1000 px, the plots keeping kPlotsWidth.
    const int want = std::min(std::clamp(total * 62 / 100, sideBySide, 1000), total - kPlotsWidth);
    if (before.isEmpty()) {
        if (sizes[1] >= want)
            return; // the user's own width is enough
        before = sizes;
    }
    // Widened here: follows the window (narrower, the plots keep kPlotsWidth), never
    // narrower than the user's own width.
    const int target = std::max(want, before[1]);
    if (sizes[1] != target)
        splitter.setSizes({total - target, target});
}

} // namespace riasmc::ui
