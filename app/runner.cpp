#include "app/runner.h"

#include "app/run_controller.h"
#include "app/run_session.h"
#include "app/version.h"

#include <QDateTime>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <chrono>
#include <cmath>
#include <thread>

namespace riasmc::app {

namespace {

QJsonValue jsonNumber(double v)
{
    return std::isfinite(v) ? QJsonValue(v) : QJsonValue(QJsonValue::Null);
}

} // namespace

dev::PluginRegistry &pluginRegistry()
{
    // Scanned once, on first use, from whichever thread comes first (the tuner's workers
    // create sim devices in parallel): a static's initialisation is thread-safe.
    struct Scanned
    {
        Scanned() { registry.scan(); }
        dev::PluginRegistry registry;
    };
    static Scanned scanned;
    return scanned.registry;
}

dev::Result configureDevice(dev::Device &device, const RunConfig &config)
{
    if (device.info().simulatesPlant)
        return device.configure(config.deviceSettings, config.plant);
    return device.configure(config.deviceSettings);
}

long cycleCount(const RunConfig &config, double samplePeriod)
{
    if (config.durationS > 0.0)
        return std::lround(config.durationS / samplePeriod) + 1;
    return config.steps + 1;
}

QString timeUnitFor(const RunConfig &config, double samplePeriod)
{
    return config.plantType == QLatin1String("paper-section5") && samplePeriod == 1.0 &&
                   config.deviceType == QLatin1String("sim")
               ? QStringLiteral("samples")
               : QStringLiteral("s");
}

namespace {

/// The unit of a column: y's for outputs and estimates in y, u's for u, ratios for the
/// model and weight coefficients (B maps u to y; P, R map y to u), "" when dimensionless.
QString columnUnit(const QString &name, const QString &t, const QString &y, const QString &u)
{
    auto ratio = [](const QString &num, const QString &den) {
        if (num.isEmpty() && den.isEmpty())
            return QString();
        return (num.isEmpty() ? QStringLiteral("1") : num) + QLatin1Char('/') +
               (den.isEmpty() ? QStringLiteral("1") : den);
    };
    static const QStringList inY = {QStringLiteral("y_ref"),      QStringLiteral("y"),
                                    QStringLiteral("e"),          QStringLiteral("sigma_hat"),
                                    QStringLiteral("zeta_hat"),   QStringLiteral("s"),
                                    QStringLiteral("plant_zeta"), QStringLiteral("plant_w")};
    if (name == QLatin1String("t"))
        return t;
    if (inY.contains(name))
        return y;
    if (name == QLatin1String("u") || name == QLatin1String("device_u"))
        return u;
    // The health's rates (core/adaptation_health.h).
    if (name == QLatin1String("health_sigma"))
        return ratio(y, t);
    if (name == QLatin1String("health_drift"))
        return ratio(QString(), t);
    // Plant and device columns that carry their unit in the name (T_C, stress_MPa, i_A, ..).
    static const QList<QPair<QString, QString>> kSuffixes = {
        {QStringLiteral("_us"), QStringLiteral("us")},
        {QStringLiteral("_C"), QStringLiteral("°C")},
        {QStringLiteral("_MPa"), QStringLiteral("MPa")},
        {QStringLiteral("_kg"), QStringLiteral("kg")},
        {QStringLiteral("_m"), QStringLiteral("m")},
        {QStringLiteral("_A"), QStringLiteral("A")},
        {QStringLiteral("_V"), QStringLiteral("V")},
        {QStringLiteral("_s"), QStringLiteral("s")}};
    for (const auto &[suffix, unit] : kSuffixes)
        if (name.endsWith(suffix))
            return unit;
    if (name.size() >= 2 && name[1].isDigit()) {
        if (name[0] == QLatin1Char('b'))
            return ratio(y, u);
        if (name[0] == QLatin1Char('p'))
            return ratio(u, y);
    }
    if (name == QLatin1String("R"))
        return ratio(u, y);
    return QString();
}

} // namespace

QJsonObject runIdentity(const RunConfig &config, const QDateTime &startUtc)
{
    QJsonObject o;
    o.insert(QStringLiteral("program"), QStringLiteral("riasmc-tuner"));
    o.insert(QStringLiteral("version"), QStringLiteral(RIASMC_VERSION));
    o.insert(QStringLiteral("preset"), config.presetName);
    o.insert(QStringLiteral("controller"), config.controllerType);
    o.insert(QStringLiteral("overrides"), QJsonArray::fromStringList(config.overrides));
    QJsonObject byKey;
    for (const QString &assignment : config.overrides) {
        const int eq = assignment.indexOf(QLatin1Char('='));
        if (eq > 0)
            byKey.insert(assignment.left(eq).trimmed(),
                         valueAt(config.json, assignment.left(eq).trimmed()));
    }
    o.insert(QStringLiteral("override_values"), byKey);
    o.insert(QStringLiteral("plant_seed"), static_cast<double>(config.seed));
    o.insert(QStringLiteral("start_time"),
             (startUtc.isValid() ? startUtc : QDateTime::currentDateTimeUtc())
                 .toUTC()
                 .toString(Qt::ISODateWithMs));
    return o;
}

QString plantNotUsedNote(const RunConfig &config, const dev::DeviceInfo &device)
{
    if (device.simulatesPlant || !config.json.contains(QStringLiteral("plant")))
        return {};
    return QStringLiteral("device.type = ") + QString::fromStdString(device.name) +
           QStringLiteral(" drives real hardware: the preset's plant section (initial "
                          "temperature, load events, disturbances, plant parameters) is not "
                          "used; the run keeps the reference, the controller and the safety "
                          "settings (output limits, slew rate, watchdog)");
}

QJsonObject runMetadata(const RunConfig &config, const QDateTime &startUtc,
                        const dev::DeviceInfo *device, const CsvLayout *layout, double samplePeriod)
{
    QJsonObject o;
    o.insert(QStringLiteral("format"), QStringLiteral("riasmc-run"));
    o.insert(QStringLiteral("format_version"), 1);
    const QJsonObject id = runIdentity(config, startUtc);
    for (auto it = id.begin(); it != id.end(); ++it)
        o.insert(it.key(), it.value());
    o.insert(QStringLiteral("preset_description"), config.presetDescription);
    QJsonObject params;
    for (const QString &line : flattenedParameters(config.json)) {
        const QString key = line.section(QStringLiteral(" = "), 0, 0);
        params.insert(key, valueAt(config.json, key));
    }
    o.insert(QStringLiteral("parameters"), params);
    o.insert(QStringLiteral("sample_period"), samplePeriod);
    const QString timeUnit = timeUnitFor(config, samplePeriod);
    o.insert(QStringLiteral("time_unit"), timeUnit);
    QString yUnit, uUnit;
    if (device) {
        yUnit = QString::fromStdString(device->yUnit);
        uUnit = QString::fromStdString(device->uUnit);
        QJsonObject d;
        d.insert(QStringLiteral("type"), QString::fromStdString(device->name));
        d.insert(QStringLiteral("version"), QString::fromStdString(device->version));
        d.insert(QStringLiteral("name"), QString::fromStdString(device->displayName));
        d.insert(QStringLiteral("input"), QString::fromStdString(device->yName));
        d.insert(QStringLiteral("input_unit"), yUnit);
        d.insert(QStringLiteral("output"), QString::fromStdString(device->uName));
        d.insert(QStringLiteral("output_unit"), uUnit);
        d.insert(QStringLiteral("safe_output"), device->safeOutput);
        o.insert(QStringLiteral("device"), d);
        if (const QString note = plantNotUsedNote(config, *device); !note.isEmpty()) {
            o.insert(QStringLiteral("plant_used"), false);
            o.insert(QStringLiteral("plant_note"), note);
        }
    }
    if (layout) {
        QJsonArray columns;
        QJsonObject units;
        for (const std::string &n : csvColumnNames(*layout)) {
            const QString name = QString::fromStdString(n);
            const QString unit = columnUnit(name, timeUnit, yUnit, uUnit);
            columns.append(name);
            units.insert(name, unit);
        }
        o.insert(QStringLiteral("columns"), columns);
        o.insert(QStringLiteral("units"), units);
    }
    return o;
}

QStringList csvMetadata(const QJsonObject &meta)
{
    QStringList lines;
    lines << meta.value(QStringLiteral("program")).toString() + QLatin1Char(' ') +
                 meta.value(QStringLiteral("version")).toString();
    lines << QStringLiteral("date ") + meta.value(QStringLiteral("start_time")).toString();
    lines << QStringLiteral("preset ") + meta.value(QStringLiteral("preset")).toString();
    const QJsonObject params = meta.value(QStringLiteral("parameters")).toObject();
    for (auto it = params.begin(); it != params.end(); ++it) // QJsonObject keys are sorted
        lines << QStringLiteral("param ") + it.key() + QStringLiteral(" = ") + jsonText(it.value());
    if (meta.contains(QStringLiteral("device"))) {
        const QJsonObject d = meta.value(QStringLiteral("device")).toObject();
        auto text = [&d](const char *key) { return d.value(QLatin1String(key)).toString(); };
        lines << QStringLiteral("device ") + text("type") + QLatin1Char(' ') + text("version") +
                     QStringLiteral(": ") + text("name");
        lines << QStringLiteral("device input ") + text("input") + QStringLiteral(" [") +
                     text("input_unit") + QStringLiteral("], output ") + text("output") +
                     QStringLiteral(" [") + text("output_unit") +
                     QStringLiteral("], safe output ") +
                     QString::number(d.value(QStringLiteral("safe_output")).toDouble());
    }
    const QJsonObject units = meta.value(QStringLiteral("units")).toObject();
    QStringList withUnits;
    for (const QJsonValue &c : meta.value(QStringLiteral("columns")).toArray())
        if (!units.value(c.toString()).toString().isEmpty())
            withUnits << c.toString() + QStringLiteral(" [") +
                             units.value(c.toString()).toString() + QLatin1Char(']');
    if (!withUnits.isEmpty())
        lines << QStringLiteral("units ") + withUnits.join(QStringLiteral(", "));
    return lines;
}

RunResult executeRun(const RunConfig &config, const RunOptions &options)
{
    RunResult result;
    SessionOptions so;
    so.pacing = options.pacing;
    so.csvPath = options.csvPath;
    so.csvComments = options.csvComments;
    so.startUtc = options.startUtc;
    so.streamUrl = options.streamUrl;
    so.streamRateHz = options.streamRateHz;
    so.ringCapacity = 0; // sized by the session from the rate: not 39 MB per ring
    // Unpaced, nothing here reads the statistics while the loop runs: the samples go to
    // take() on the control thread itself, without a ring and a hand-off between threads.
    so.samplesOnLoopThread = true;
    so.health = options.health;
    so.twin = options.twin;
    RunController run;
    int alarmColumn = -1; // the twin's twin_alarm among the extra columns (set before start)
    bool inAlarm = false;
    run.setSampleSink([&](const Sample &s) {
        if (alarmColumn >= 0 && alarmColumn < s.nExtra) {
            const bool alarm = s.extra[alarmColumn] > 0.5;
            if (alarm && !inAlarm && result.twinAlarms++ == 0)
                result.twinFirstAlarm = s.t;
            inAlarm = alarm;
        }
        if (options.plot)
            result.plot.append(s);
        if (options.collect)
            result.samples.push_back(s); // grows as needed: nothing reserved (or locked) up front
    });
    if (!run.open(config, so)) {
        if (run.state() != RunController::State::Fault)
            throw ConfigError{run.lastMessage()}; // refused: nothing ran
        result.status = RunResult::Status::Fault;
        result.message = run.lastMessage();
        return result;
    }
    const dev::DeviceInfo &info = run.session()->deviceInfo();
    result.samplePeriod = run.session()->samplePeriod();
    result.layout = run.session()->layout();
    result.yUnit = QString::fromStdString(info.yUnit);
    result.uUnit = QString::fromStdString(info.uUnit);
    for (std::size_t i = 0; i < result.layout.extraNames.size(); ++i)
        if (options.twin && result.layout.extraNames[i] == "twin_alarm")
            alarmColumn = static_cast<int>(i);
    result.timeUnit = timeUnitFor(config, result.samplePeriod);
    result.plantNote = plantNotUsedNote(config, info);
    if (!run.start()) {
        result.status = RunResult::Status::Fault;
        result.message = run.lastMessage();
        return result;
    }
    const bool paced = options.pacing.mode != Pacing::Mode::Fast;
    while (run.state() == RunController::State::Running ||
           run.state() == RunController::State::Stopping) {
        if (options.stop && options.stop->load() && run.state() == RunController::State::Running)
            run.stop(options.stopReason ? options.stopReason() : std::string());
        if (run.poll() == 0 && run.session())
            // Unpaced, the samples do not come through this thread (above): it only waits
            // for the end (or a stop) and looks every millisecond.
            std::this_thread::sleep_for(std::chrono::microseconds(paced ? 2000 : 1000));
    }
    const RunEnd &end = run.lastEnd();
    const RunStats stats = run.stats();
    result.cycles = stats.samples;
    result.outcome = end.outcome;
    result.warnings = end.warnings;
    result.metrics = stats.metrics;
    result.latency = end.latency;
    result.realtimeStatus = end.realtimeStatus;
    result.droppedSamples = end.droppedSamples;
    result.recordedRows = end.recordedRows;
    result.streamSent = end.streamSent;
    result.streamDropped = end.streamDropped;
    result.unrecordedSamples = end.unrecordedSamples;
    result.recordPath = end.recordPath;
    result.deviceStats = end.deviceStats;
    result.deviceNotice = end.deviceNotice;
    result.health = end.health;
    if (result.outcome.end == LoopOutcome::End::Fault) {
        result.status = RunResult::Status::Fault;
        result.message = QString::fromStdString(result.outcome.message);
    }
    return result;
}

QJsonObject healthSummaryJson(const HealthSummary &h)
{
    QJsonObject o;
    o.insert(QStringLiteral("windows"), static_cast<double>(h.windows));
    o.insert(QStringLiteral("update_share"), jsonNumber(h.updateShare));
    o.insert(QStringLiteral("min_excitation"), jsonNumber(h.minExcitation));
    o.insert(QStringLiteral("min_variation"), jsonNumber(h.minVariation));
    o.insert(QStringLiteral("median_variation"), jsonNumber(h.medianVariation));
    o.insert(QStringLiteral("max_drift_per_s"), jsonNumber(h.maxDrift));
    o.insert(QStringLiteral("max_sigma_growth_per_s"), jsonNumber(h.maxSigmaGrowth));
    o.insert(QStringLiteral("min_rcond"), jsonNumber(h.minRcond));
    static const char *const kNames[3] = {"starved", "drifting", "placement"};
    QJsonObject warnings, first;
    for (int i = 0; i < 3; ++i) {
        warnings.insert(QLatin1String(kNames[i]), static_cast<double>(h.warnings[i]));
        first.insert(QLatin1String(kNames[i]),
                     h.firstWarning[i] >= 0.0 ? QJsonValue(h.firstWarning[i]) : QJsonValue());
    }
    o.insert(QStringLiteral("warnings"), warnings);
    o.insert(QStringLiteral("first_warning_s"), first);
    return o;
}

QString healthSummaryText(const HealthSummary &h)
{
    if (h.windows == 0)
        return std::isnan(h.updateShare) ? QStringLiteral("no estimator to watch")
                                         : QStringLiteral("the run was shorter than one window");
    auto g = [](double v) {
        return std::isfinite(v) ? QString::number(v, 'g', 3) : QStringLiteral("-");
    };
    QString text =
        QStringLiteral("dead zone let %1 % of the samples update, excitation min %2, "
                       "variation median %3, theta drift max %4 /s, sigma growth max %5 /s, "
                       "placement rcond min %6")
            .arg(g(100.0 * h.updateShare), g(h.minExcitation), g(h.medianVariation), g(h.maxDrift),
                 g(h.maxSigmaGrowth), g(h.minRcond));
    static const char *const kNames[3] = {"starved", "drifting", "placement near singular"};
    QStringList raised;
    for (int i = 0; i < 3; ++i)
        if (h.warnings[i] > 0)
            raised << QStringLiteral("%1 %2x (first at t = %3)")
                          .arg(QLatin1String(kNames[i]))
                          .arg(h.warnings[i])
                          .arg(g(h.firstWarning[i]));
    return text + (raised.isEmpty()
                       ? QStringLiteral("; no warning")
                       : QStringLiteral("; warnings: ") + raised.join(QStringLiteral(", ")));
}

QJsonObject deviceStatsJson(const dev::DeviceStats &d)
{
    QJsonObject o;
    o.insert(QStringLiteral("frames_sent"), static_cast<double>(d.framesSent));
    o.insert(QStringLiteral("frames_received"), static_cast<double>(d.framesReceived));
    o.insert(QStringLiteral("lost_frames"), static_cast<double>(d.lostFrames));
    o.insert(QStringLiteral("late_frames"), static_cast<double>(d.lateFrames));
    o.insert(QStringLiteral("error_frames"), static_cast<double>(d.errorFrames));
    o.insert(QStringLiteral("device_errors"), static_cast<double>(d.deviceErrors));
    o.insert(QStringLiteral("stale_cycles"), static_cast<double>(d.staleCycles));
    o.insert(QStringLiteral("skipped_samples"), static_cast<double>(d.skippedSamples));
    if (d.clockRatio > 0.0)
        o.insert(QStringLiteral("clock_ratio"), d.clockRatio);
    return o;
}

QJsonObject metricsJson(const Metrics &m, const RunConfig *config, const QDateTime &startUtc)
{
    QJsonObject o = config ? runIdentity(*config, startUtc) : QJsonObject();
    o.insert(QStringLiteral("samples"), static_cast<double>(m.samples));
    o.insert(QStringLiteral("rmse"), jsonNumber(m.rmse));
    o.insert(QStringLiteral("mad"), jsonNumber(m.mad));
    o.insert(QStringLiteral("iae"), jsonNumber(m.iae));
    o.insert(QStringLiteral("peak_error"), jsonNumber(m.peakError));
    o.insert(QStringLiteral("max_overshoot_pct"), jsonNumber(m.maxOvershootPct));
    o.insert(QStringLiteral("settling_time"), jsonNumber(m.settlingTime));
    o.insert(QStringLiteral("segments"), m.segments);
    o.insert(QStringLiteral("total_variation_u"), jsonNumber(m.totalVariationU));
    o.insert(QStringLiteral("u_min"), jsonNumber(m.uMin));
    o.insert(QStringLiteral("u_max"), jsonNumber(m.uMax));
    o.insert(QStringLiteral("non_finite"), static_cast<double>(m.nonFinite));
    return o;
}

} // namespace riasmc::app
