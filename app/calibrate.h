#pragma once
// The `calibrate` command (docs/calibration-guide.md): the SMA plant's physical parameters
// fitted to recordings of a rig (core/sma_calibration.h), searched by NLopt's BOBYQA from
// several seeded starts and polished by Levenberg-Marquardt; the result as a preset that
// `run`, `tune` and the GUI take, and a report.
//
//   riasmc-tuner calibrate RUN.csv [RUN.csv ...] [--fit KEY,KEY] [--validate RUN.csv]
//        [--preset BASE] [--out PLANT.json] [--report DIR] [--jobs N] [--seed N]
//        [--starts N] [--max-evaluations N]
//
// The preset written: the base preset (default sma-setpoint-500g) with its plant section
// holding the estimates, and a "calibration" section with what the fit found (the
// estimates with their 95 % intervals and the residual statistics: `run --twin` sets its
// residual monitor from them, `tune --variations-from` its variation box).
//
// Threading: CLI thread (the fit runs --jobs worker threads of its own).

#include "core/sma_calibration.h"

#include <QJsonObject>
#include <QString>
#include <QStringList>

namespace riasmc::app {

int commandCalibrate(const QStringList &args);
QString calibrateHelpText();

/// Reads a recording: the header must name u and y (t, when present, gives the sample period;
/// else fallbackPeriod). @throws ConfigError naming the file, the line and the column.
SmaRecording readRecording(const QString &path, double fallbackPeriod);

/// What a calibrated preset says of its fit ("calibration" section); found is false when the
/// preset has none.
struct CalibrationSummary
{
    bool found = false;
    double residualStd = 0.0;  ///< m, over the calibration recordings
    double residualMean = 0.0; ///< m
    struct Interval
    {
        QString key; ///< plant.KEY
        double value = 0.0, lo = 0.0, hi = 0.0;
        bool identifiable = true;
    };
    QList<Interval> intervals;
};
CalibrationSummary calibrationSummary(const QJsonObject &preset);

} // namespace riasmc::app
