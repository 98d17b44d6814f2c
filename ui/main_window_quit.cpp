// The main window's E-STOP and the operator's questions and quit: the E-STOP (the run's safe
// output, a tuning search stopped), the estimator reset asked for the run it is about, and
// Quit: asked (non-modally: Esc still reaches the E-STOP) when it would end a run on hardware
// or drop edits or tuning results, which are then kept.
#include "app/run_config.h"
#include "ui/main_window.h"
#include "ui/nonmodal.h"
#include "ui/param_editor.h"
#include "ui/tuning_panel.h"

#include <QCloseEvent>
#include <QDateTime>
#include <QDir>
#include <QFileInfo>
#include <QMessageBox>
#include <QPointer>
#include <QTextStream>
#include <algorithm>

namespace riasmc::ui {

void MainWindow::eStop()
{
    m_run->eStop();
    // A search is not a run, but the operator who presses E-STOP wants everything to stop: it
    // ends after the evaluations under way (the evaluated ones are kept), and the message
    // says so beside the run's.
    if (m_tuningPanel->searching()) {
        m_tuningPanel->stopSearch(tr("E-STOP"));
        showMessage(m_message + QLatin1Char(' ') +
                        tr("The tuning search is stopped (E-STOP); its evaluations so far are "
                           "kept."),
                    true);
    }
}

void MainWindow::requestEstimatorReset()
{
    if (!m_run->canResetEstimator())
        return;
    // The question is about this run: void (and closed) once it has ended.
    const int run = m_run->runId();
    QPointer<QMessageBox> box = confirm(
        this, tr("Reset estimator"),
        tr("Reset the estimator of the running controller (run %1, %2)?\n\nθ̂, σ̂ and r go back "
           "to θ̂(0), σ̂(0) and r(0) at the next cycle and the controller re-adapts from there: u "
           "may drop (on the SMA rig to 0 for about 0.3 s) and y sag meanwhile.")
            .arg(run)
            .arg(QFileInfo(runCsvPath()).completeBaseName()),
        tr("Reset estimator"), [this, run] {
            if (m_run->runId() != run || !m_run->canResetEstimator()) {
                showMessage(tr("Reset estimator: not done; the question was asked for run %1, "
                               "which has ended")
                                .arg(run),
                            true);
                return;
            }
            resetEstimator();
        });
    connect(m_run, &app::RunController::sessionClosed, box, [box] {
        if (box)
            box->close();
    });
}

bool MainWindow::unsavedParameterEdits() const
{
    const ParamEditor *editor = activeEditor();
    if (editor->canApply())
        return true;
    // Applied, not saved: the controller's values differ from the preset's (a device or a
    // scenario chosen is not an edit to keep).
    return std::any_of(m_modifiedDiff.begin(), m_modifiedDiff.end(), [](const QString &line) {
        return line.startsWith(QLatin1String("controller."));
    });
}

QStringList MainWindow::quitConsequences() const
{
    QStringList out;
    const bool running = state() == RunState::Running || state() == RunState::Stopping;
    if (app::RunSession *s = session();
        s && running && s->config().deviceType != QLatin1String("sim"))
        out << tr("The run on %1 is stopped: its output goes to the safe value; its record is "
                  "kept.")
                   .arg(s->config().deviceType);
    const ParamEditor *editor = activeEditor();
    if (unsavedParameterEdits()) {
        if (editor->canApply() && !editor->editedValues())
            out << tr("The parameter edits are kept as a user preset, except the field that "
                      "does not parse (%1).")
                       .arg(editor->reason());
        else
            out << tr("The parameter edits (not saved) are kept as a user preset in %1.")
                       .arg(QDir::toNativeSeparators(app::userPresetFolder()));
    }
    if (!m_tuningPanel->rows().empty() || m_tuningPanel->searching())
        out << tr("%1The %2 tuning evaluations are kept in %3.")
                   .arg(m_tuningPanel->searching() ? tr("The search is stopped. ") : QString())
                   .arg(m_tuningPanel->rows().size())
                   .arg(QDir::toNativeSeparators(runsFolder()));
    return out;
}

QStringList MainWindow::keepUnsaved()
{
    QStringList kept;
    const QString stamp = QDateTime::currentDateTime().toString(QStringLiteral("yyyyMMdd-HHmmss"));
    // The edits: the effective preset with the form's values (edited where they parse).
    const ParamEditor *editor = activeEditor();
    if (unsavedParameterEdits()) {
        app::RunRequest r = request();
        if (const auto edited = editor->editedValues())
            r.params = *edited;
        QJsonObject preset = app::RunController::composedPreset(r);
        preset[QStringLiteral("description")] =
            tr("Edits of %1 (%2 controller) kept when the GUI quit on %3")
                .arg(QFileInfo(presetName()).completeBaseName(), m_controllerType,
                     QDateTime::currentDateTime().toString(QStringLiteral("yyyy-MM-dd HH:mm")));
        const QString path = userPresetsFolder() + QLatin1Char('/') +
                             QFileInfo(presetName()).completeBaseName() +
                             QStringLiteral("-unsaved-") + stamp + QStringLiteral(".json");
        QString error;
        if (app::RunController::savePreset(path, preset, &error))
            kept << path;
    }
    // The tuning results: the search stopped, its evaluations as `tune` writes them.
    if (m_tuningPanel->searching())
        m_tuningPanel->stopSearch(tr("the GUI quits"));
    if (!m_tuningPanel->rows().empty()) {
        const QString path =
            runsFolder() + QStringLiteral("/tuning-") + stamp + QStringLiteral("/evaluations.csv");
        QString error;
        if (m_tuningPanel->saveEvaluations(path, &error))
            kept << path;
    }
    return kept;
}

void MainWindow::closeEvent(QCloseEvent *event)
{
    // Quit (Ctrl+Q, the window's close button) during a run on hardware, with edits not
    // saved or with tuning results: asked first, non-modally (Esc, the E-STOP, acts while
    // the question is open; the run goes on meanwhile), and what can be kept is kept.
    if (!m_quitConfirmed) {
        const QStringList consequences = quitConsequences();
        if (!consequences.isEmpty()) {
            event->ignore();
            if (m_quitQuestion) {
                m_quitQuestion->raise();
                m_quitQuestion->activateWindow();
                return;
            }
            m_quitQuestion =
                confirm(this, tr("Quit"),
                        tr("Quit RIASMC Tuner?\n\n%1").arg(consequences.join(QStringLiteral("\n"))),
                        tr("Quit"), [this] {
                            m_quitConfirmed = true;
                            close();
                        });
            m_quitQuestion->setObjectName(QStringLiteral("quitBox"));
            return;
        }
    }
    const QStringList kept = keepUnsaved();
    for (const QString &path : kept)
        QTextStream(stderr) << "riasmc-tuner: kept " << path << "\n";
    saveSettings();
    m_run->shutdown();
    event->accept();
}

} // namespace riasmc::ui
