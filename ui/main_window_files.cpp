// The main window's files: presets loaded and saved (in the user presets folder, through
// non-modal dialogs; a preset is refused before its dialog opens while a device is live), a
// run's CSV exported, recorded runs overlaid on the plots, and the plots saved as a titled PNG.
#include "app/run_config.h"
#include "ui/dashboard.h"
#include "ui/files_tab.h"
#include "ui/main_window.h"
#include "ui/nonmodal.h"
#include "ui/run_csv.h"
#include "ui/run_list.h"
#include "ui/run_panel.h"

#include <QDateTime>
#include <QDir>
#include <QFileInfo>

namespace riasmc::ui {

void MainWindow::loadPresetDialog()
{
    if (const QString why = m_run->loadRefusal(); !why.isEmpty()) {
        showMessage(why, true); // refused before any dialog opens
        return;
    }
    withFile(tr("Load preset"), userPresetsFolder(), tr("Preset (*.json)"), false,
             &MainWindow::loadPresetFile);
}

void MainWindow::savePresetDialog()
{
    // In the user presets folder (where the preset list finds them), named after the preset
    // and the controller: sma-setpoint-500g-flc.json.
    QString name = QFileInfo(presetName()).completeBaseName();
    if (controllerDiffersFromPreset())
        name += QLatin1Char('-') + m_controllerType;
    withFile(tr("Save preset"),
             userPresetsFolder() + QLatin1Char('/') + name + QStringLiteral(".json"),
             tr("Preset (*.json)"), true, &MainWindow::savePresetFile);
}

QString MainWindow::userPresetsFolder()
{
    const QString folder = app::userPresetFolder();
    QDir().mkpath(folder);
    return folder;
}

void MainWindow::withFile(const QString &title, const QString &folder, const QString &filter,
                          bool save, bool (MainWindow::*action)(const QString &, QString *))
{
    openFileDialog(this, title, folder, filter, save, [this, action](const QString &path) {
        QString error;
        if (!(this->*action)(path, &error))
            showMessage(error, true);
    });
}

bool MainWindow::exportCsv(const QString &path, QString *error)
{
    const QString csv = runCsvPath();
    QString why;
    if (csv.isEmpty())
        why = tr("Export CSV: no run recorded yet");
    else if (m_run->hasRun())
        why = tr("Export CSV: stop the run first (it is still being recorded to %1)").arg(csv);
    else if (exportRunFiles(csv, path, &why)) {
        showMessage(tr("Exported %1").arg(path), false);
        return true;
    }
    if (error)
        *error = why;
    return false;
}

bool MainWindow::openOverlay(const QString &path, QString *error)
{
    std::unique_ptr<SeriesStore> store = loadRunCsv(path, error);
    if (!store)
        return false;
    m_dashboard->addOverlay(overlayName(path), std::move(store), loadRunMarkers(path));
    showMessage(tr("Overlaid %1").arg(path), false);
    return true;
}

void MainWindow::overlayDialog()
{
    openRunDialog(
        this, runsFolder(),
        [this](const QString &csv) {
            QString error;
            if (!openOverlay(csv, &error))
                showMessage(error, true);
        },
        [this] {
            withFile(tr("Overlay a run from a file"), runsFolder(), tr("Run CSV (*.csv)"), false,
                     &MainWindow::openOverlay);
        });
}

QStringList MainWindow::plotsHeader() const
{
    // What the image shows: the run (its name, start, preset, controller), else the choices.
    const QString csv = runCsvPath();
    const RecordedRun run = csv.isEmpty() ? RecordedRun() : recordedRun(csv);
    const QString preset = run.preset.isEmpty() ? QFileInfo(presetName()).fileName() : run.preset;
    const QString controller = run.controller.isEmpty() ? m_controllerType : run.controller;
    QStringList lines;
    lines << tr("RIASMC Tuner: %1 with %2").arg(preset, controller);
    if (csv.isEmpty())
        lines << tr("No run recorded yet · preset %1 · controller %2 · %3")
                     .arg(preset, controller,
                          QDateTime::currentDateTime().toString(
                              QStringLiteral("yyyy-MM-dd HH:mm:ss")));
    else
        lines << tr("Run %1 · started %2 · preset %3 · controller %4%5")
                     .arg(QFileInfo(csv).completeBaseName(),
                          run.start.isValid() ? run.start.toLocalTime().toString(
                                                    QStringLiteral("yyyy-MM-dd HH:mm:ss"))
                                              : tr("(time unknown)"),
                          preset, controller,
                          run.device.isEmpty() ? QString() : tr(" · device %1").arg(run.device));
    const QStringList overlays = m_dashboard->overlayNames();
    if (!overlays.isEmpty())
        lines << tr("Overlaid (dash-dotted): %1").arg(overlays.join(QStringLiteral("; ")));
    return lines;
}

bool MainWindow::savePlotsPng(const QString &path, QString *error)
{
    if (!m_dashboard->savePng(path, plotsHeader(), error))
        return false;
    showMessage(tr("Saved the plots to %1").arg(path), false);
    return true;
}

bool MainWindow::loadPresetFile(const QString &path, QString *error)
{
    if (!selectPreset(path, error))
        return false;
    showMessage(tr("Loaded preset %1").arg(path), false);
    return true;
}

bool MainWindow::savePresetFile(const QString &path, QString *error)
{
    QJsonObject preset = effectivePreset();
    // A baseline controller saved from a RIASMC preset (or the other way round) is not what
    // the preset's description says: its own, with the scenario's.
    if (controllerDiffersFromPreset()) {
        const QString scenario = m_run->preset().value(QStringLiteral("description")).toString();
        preset[QStringLiteral("description")] =
            tr("%1 controller on the scenario of %2%3; saved %4")
                .arg(m_controllerType.toUpper(), QFileInfo(presetName()).completeBaseName(),
                     scenario.isEmpty() ? QString()
                                        : QStringLiteral(" (") + scenario + QLatin1Char(')'),
                     QDateTime::currentDateTime().toString(QStringLiteral("yyyy-MM-dd HH:mm")));
    }
    if (!app::RunController::savePreset(path, preset, error))
        return false;
    m_panel->refreshPresets(); // one saved in the user presets folder is in the list now
    showMessage(tr("Saved preset %1").arg(path), false);
    return true;
}

} // namespace riasmc::ui
