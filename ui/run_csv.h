#pragma once
// Reading a recorded run CSV (core/csv_format.h: the header on line 1, or after '#'
// metadata lines in the --csv-comments layout; one row per sample) back into a SeriesStore,
// to overlay a previous run on the live plots.
//
// Threading: GUI thread (plain function).

#include "ui/plot_view.h"
#include "ui/series_store.h"

#include <QList>
#include <QString>
#include <memory>

namespace riasmc::ui {

/// Loads the run's t, y_ref, y, u, e, sigma_hat, zeta_hat, chi, lambda, s and b*/a* columns.
/// Null with a message naming the file (and the line) when it cannot be read.
std::unique_ptr<SeriesStore> loadRunCsv(const QString &path, QString *error);
/// The plot markers of a recorded run's event log (NAME.events.csv beside the CSV at path):
/// its E-STOPs, resets, resumes, estimator resets, applied changes and faults, labelled as
/// the live plots label them. None when there is no event log (or it cannot be read).
QList<PlotMarker> loadRunMarkers(const QString &path);

} // namespace riasmc::ui
