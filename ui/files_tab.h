#pragma once
// The "Files & events" tab: Export CSV, Plots to PNG, Overlay a run, Clear overlays; the
// runs folder and this run's file; the run's event log (also in NAME.events.csv) with the
// engine's events described as the plots mark them.
//
// Threading: GUI thread only.

#include "app/engine/engine.h"

#include <QColor>
#include <QString>
#include <QWidget>

class QLabel;
class QListWidget;

namespace riasmc::ui {

/// An engine event as the event log's line, and the plot marker's label and colour (an
/// empty label: no marker).
struct EventView
{
    QString line, label;
    QColor colour{90, 90, 90};
};
EventView describeEvent(const EngineEvent &event);

/// Copies a recorded run (CSV, NAME.events.csv and NAME.meta.json beside it) to path.
bool exportRunFiles(const QString &csvPath, const QString &path, QString *error);
/// A run's name for an overlay: "20261212-053515-865_sma-setpoint-500g.csv" (a recorded
/// run) reads "sma-setpoint-500g 05:35:15"; any other file its base name.
QString overlayName(const QString &path);

class FilesTab : public QWidget
{
    Q_OBJECT
public:
    explicit FilesTab(QWidget *parent = nullptr);

    void showFiles(const QString &runsFolder, const QString &runCsv);
    void addLine(const QString &line);
    void clearLog();
    void scrollToEnd();

signals:
    void exportRequested();
    void savePngRequested();
    void overlayRequested();
    void clearOverlaysRequested();

private:
    QLabel *m_filesLabel;
    QListWidget *m_eventList;
    QLabel *m_noEvents = nullptr; ///< said while the log is empty
};

} // namespace riasmc::ui
