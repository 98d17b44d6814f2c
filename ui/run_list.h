#pragma once
// The runs recorded in a runs folder, named as a user knows them: by the time they started,
// their preset and their controller (from each run's NAME.meta.json), not by file name; and
// the non-modal dialog that offers them for an overlay (a file elsewhere by "Other file…").
//
// Threading: GUI thread only.

#include <QDateTime>
#include <QList>
#include <QString>
#include <functional>

class QWidget;

namespace riasmc::ui {

struct RecordedRun
{
    QString csvPath;
    QDateTime start; ///< meta.json's start_time (invalid: not known)
    QString preset, controller, device;
    /// "2026-12-25 10:31:02 · sma-setpoint-500g · riasmc · sim" (local time).
    QString label() const;
};

/// What NAME.meta.json (or, while the run records, NAME.meta.json.part) beside csvPath says;
/// the fields it lacks stay empty.
RecordedRun recordedRun(const QString &csvPath);
/// The runs in folder (NAME.csv; not the .events.csv beside them, not a .part), newest first.
QList<RecordedRun> recordedRuns(const QString &folder);

/// The dialog "Overlay a previous run": the runs of folder by label(); done(csv) for the one
/// chosen (Overlay or a double-click), other() for "Other file…". Non-modal, deletes itself.
void openRunDialog(QWidget *parent, const QString &folder,
                   std::function<void(const QString &csv)> done, std::function<void()> other);

} // namespace riasmc::ui
