#pragma once
// The headless runner: builds the controller, the plant and the reference of a RunConfig,
// runs the control loop and writes the artefacts (CSV, metrics JSON, plot).
//
// Threading: CLI / GUI thread; the loop runs on the calling thread.

#include "app/run_config.h"
#include "core/controller.h"
#include "core/csv_format.h"
#include "core/metrics.h"
#include "core/plant.h"
#include "core/run_loop.h"

#include <QJsonObject>
#include <memory>
#include <vector>

namespace riasmc::app {

std::unique_ptr<Controller> makeController(const RunConfig &config);
std::unique_ptr<Plant> makePlant(const RunConfig &config);

struct RunResult
{
    std::vector<Sample> samples;
    Metrics metrics;
    LoopOutcome outcome;
    CsvLayout layout;
    double samplePeriod = 1.0;
    QString outputUnit, inputUnit, timeUnit;
};

/// Number of loop cycles: scenario.steps + 1 (k = 0..steps), or duration / Ts + 1.
long cycleCount(const RunConfig &config, double samplePeriod);

RunResult executeRun(const RunConfig &config, const Pacing &pacing);

/// '#' metadata lines: tool version, date, preset, every parameter.
QStringList csvMetadata(const RunConfig &config);
bool writeCsv(const QString &path, const RunResult &result, const RunConfig &config,
              QString *error);
QJsonObject metricsJson(const Metrics &metrics);

} // namespace riasmc::app
