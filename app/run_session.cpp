#include "app/run_session.h"

#include "app/file_names.h"

#include "app/engine/device_io.h"
#include "app/runner.h"

#include "core/excitation_controller.h"
#include "core/flc_controller.h"
#include "core/pid_controller.h"
#include <QJsonDocument>
#include <algorithm>
#include <cmath>
#include <cstdio>

namespace riasmc::app {

namespace {

/// A refusal: invalid input, nothing runs (ConfigError, exit status 2).
[[noreturn]] void refuse(const QString &message)
{
    throw ConfigError{message};
}

/// The record's configuration (the CSV, its metadata sidecar and header lines).
RecorderConfig recorderConfigFor(const RunConfig &config, const SessionOptions &options,
                                 const dev::DeviceInfo &info, const CsvLayout &layout,
                                 double samplePeriod)
{
    RecorderConfig rc;
    rc.path = argumentBytes(options.csvPath).toStdString(); // bytes as given
    const QJsonObject meta = runMetadata(config, options.startUtc, &info, &layout, samplePeriod);
    rc.metadataJson = QJsonDocument(meta).toJson(QJsonDocument::Indented).toStdString();
    if (options.csvComments)
        for (const QString &line : csvMetadata(meta))
            rc.headerLines.push_back(line.toStdString());
    rc.layout = layout;
    return rc;
}

/// A device that faults at connection still leaves the record a run promises: the CSV (its
/// header, no rows), NAME.events.csv with the fault and the run_end event, NAME.meta.json.
/// Best effort: a record that cannot be made leaves the fault's message as it is.
void recordConnectionFault(const RunConfig &config, const SessionOptions &options,
                           dev::Device &device, const QString &message)
{
    if (options.csvPath.isEmpty())
        return;
    try {
        const dev::DeviceInfo info = device.info();
        const double period =
            config.scenarioJson.contains(QStringLiteral("sample_period_s"))
                ? config.scenarioJson.value(QStringLiteral("sample_period_s")).toDouble()
            : info.samplePeriod > 0.0    ? info.samplePeriod
            : info.samplePeriods.empty() ? 0.005
                                         : info.samplePeriods.front();
        const std::unique_ptr<Controller> controller = makeController(config);
        const Reference reference =
            buildReference(config.referenceJson, QStringLiteral("scenario.reference"));
        DeviceIo io(device);
        EngineConfig ec;
        ec.samplePeriod = period;
        ec.cycles = 0;
        ec.pacing = options.pacing;
        ec.ringCapacity = 16;
        Engine engine(*controller, io, reference, ec);
        Sample first;
        controller->fillSample(first);
        const CsvLayout layout =
            layoutFor(first, info.extraColumns, options.pacing.mode != Pacing::Mode::Fast);
        Recorder recorder(engine.addSampleConsumer(16), &engine.addEventConsumer(),
                          recorderConfigFor(config, options, info, layout, period));
        std::string why;
        if (!recorder.open(&why))
            return;
        const std::string text = message.toStdString();
        EngineEvent ev;
        ev.kind = EngineEvent::Kind::Fault;
        std::snprintf(ev.text, sizeof ev.text, "%s", text.c_str());
        engine.logEvent(ev);
        ev.kind = EngineEvent::Kind::RunEnd;
        std::snprintf(ev.text, sizeof ev.text, "run ended by a fault after 0 samples: %s",
                      text.c_str());
        engine.logEvent(ev);
        recorder.start();
        recorder.finish(nullptr);
    } catch (const std::exception &) {
        // An invalid controller or reference: the fault's message stands; nothing recorded.
    }
}

} // namespace

std::unique_ptr<Controller> makeController(const RunConfig &config, double samplePeriod)
{
    if (config.controllerType == QLatin1String("excitation"))
        return std::make_unique<ExcitationController>(config.excitation, samplePeriod);
    if (config.controllerType == QLatin1String("flc"))
        return std::make_unique<FlcController>(config.flc);
    if (config.controllerType == QLatin1String("pid"))
        return std::make_unique<PidController>(config.pid);
    return std::make_unique<RiasmcController>(config.riasmc);
}

double loopSamplePeriod(const RunConfig &config, const dev::DeviceInfo &info)
{
    // The loop period: the scenario's, else the one the device is configured for, else the
    // first it supports. A scenario period the device does not support is refused.
    const double period = info.samplePeriod > 0.0      ? info.samplePeriod
                          : info.samplePeriods.empty() ? 0.005
                                                       : info.samplePeriods.front();
    if (!config.scenarioJson.contains(QStringLiteral("sample_period_s")))
        return period;
    const double wanted = config.scenarioJson.value(QStringLiteral("sample_period_s")).toDouble();
    const std::vector<double> &supported = info.samplePeriods;
    const auto same = [wanted](double p) {
        return std::abs(p - wanted) <= 1e-9 * std::max(1.0, p);
    };
    if (info.samplePeriod > 0.0 && !same(info.samplePeriod))
        refuse(QStringLiteral("scenario.sample_period_s = %1 differs from the %2 s device "
                              "%3 is configured for: change the device's rate setting, or "
                              "remove scenario.sample_period_s (--set "
                              "scenario.sample_period_s=null)")
                   .arg(wanted, 0, 'g', 6)
                   .arg(info.samplePeriod, 0, 'g', 6)
                   .arg(config.deviceType));
    const bool ok = supported.empty() || std::any_of(supported.begin(), supported.end(), same);
    if (!ok) {
        QStringList list;
        for (double p : supported)
            list << QString::number(p, 'g', 6);
        refuse(QStringLiteral("scenario.sample_period_s = %1 is not supported by device "
                              "%2: valid is one of %3 s")
                   .arg(wanted, 0, 'g', 6)
                   .arg(config.deviceType, list.join(QStringLiteral(", "))));
    }
    return wanted;
}

EngineConfig engineConfigFor(const RunConfig &config, const dev::DeviceInfo &info,
                             double samplePeriod, long cycles)
{
    EngineConfig ec;
    ec.samplePeriod = samplePeriod;
    ec.cycles = cycles;
    ec.outputMin = info.uRange.min;
    ec.outputMax = info.uRange.max;
    ec.slewRate = config.slewRate;
    ec.watchdogCycles = config.watchdogCycles;
    return ec;
}

std::unique_ptr<RunSession> RunSession::create(const RunConfig &config,
                                               const SessionOptions &options, QString *error)
{
    auto fault = [&](const QString &message) -> std::unique_ptr<RunSession> {
        if (error)
            *error = message;
        return nullptr;
    };
    std::unique_ptr<RunSession> s(new RunSession());
    s->m_config = config;

    dev::PluginRegistry &registry = pluginRegistry();
    dev::DeviceFactory *factory = registry.factory(config.deviceType);
    if (!factory) {
        const QString found = registry.backendNames().join(QStringLiteral(", "));
        QString errors;
        for (const dev::PluginRecord &r : registry.records())
            if (!r.loaded)
                errors += QStringLiteral("; ") + r.path + QStringLiteral(": ") + r.error;
        refuse(QStringLiteral("device.type = \"") + config.deviceType +
               QStringLiteral("\": no such device backend (found: ") +
               (found.isEmpty() ? QStringLiteral("none") : found) + QStringLiteral("; searched ") +
               dev::PluginRegistry::defaultSearchPath().join(QLatin1Char(':')) + errors +
               QLatin1Char(')'));
    }
    s->m_device = factory->create();
    if (const dev::Result v =
            dev::Device::validateSettings(s->m_device->info(), config.deviceSettings, nullptr);
        !v)
        refuse(QString::fromStdString(v.message));
    // A start-up SDO the device refused ("device.sdo entry N ...") is a configuration error
    // (exit 2): the preset asks for something the hardware does not take. Other failures
    // of configure() are device faults (exit 3).
    if (const dev::Result r = configureDevice(*s->m_device, config);
        !r && r.message.rfind("device.sdo ", 0) == 0)
        refuse(QStringLiteral("device ") + config.deviceType + QStringLiteral(": ") +
               QString::fromStdString(r.message));
    else if (!r) {
        const QString message = QStringLiteral("device ") + config.deviceType +
                                QStringLiteral(": ") + QString::fromStdString(r.message);
        recordConnectionFault(config, options, *s->m_device, message);
        return fault(message);
    }
    s->m_info = s->m_device->info();
    s->m_samplePeriod = loopSamplePeriod(config, s->m_info);
    s->m_cycles = cycleCount(config, s->m_samplePeriod);

    try {
        s->m_controller = makeController(config, s->m_samplePeriod);
    } catch (const std::exception &e) {
        refuse(QString::fromUtf8(e.what()));
    }
    s->m_reference = std::make_unique<Reference>(
        buildReference(config.referenceJson, QStringLiteral("scenario.reference")));
    s->m_io = std::make_unique<DeviceIo>(*s->m_device);

    EngineConfig ec = engineConfigFor(config, s->m_info, s->m_samplePeriod, s->m_cycles);
    ec.pacing = options.pacing;
    ec.ringCapacity = options.ringCapacity;
    if (ec.ringCapacity == 0) {
        const double perSecond = options.pacing.mode == Pacing::Mode::Scaled
                                     ? options.pacing.factor / s->m_samplePeriod
                                     : 1.0 / s->m_samplePeriod;
        ec.ringCapacity =
            options.pacing.mode == Pacing::Mode::Fast
                ? 4096
                : static_cast<std::size_t>(std::clamp(2.0 * perSecond, 4096.0, 65536.0));
    }
    s->m_engine = std::make_unique<Engine>(*s->m_controller, *s->m_io, *s->m_reference, ec);
    if (options.loopThreadSink && options.pacing.mode == Pacing::Mode::Fast) {
        struct Forward final : SampleSink
        {
            explicit Forward(std::function<void(const Sample &)> f) : f(std::move(f)) {}
            void consume(const Sample &sample) override { f(sample); }
            std::function<void(const Sample &)> f;
        };
        s->m_loopThreadSink = std::make_unique<Forward>(options.loopThreadSink);
        s->m_engine->setLoopThreadConsumer(s->m_loopThreadSink.get());
    } else {
        s->m_collector = &s->m_engine->addSampleConsumer();
    }
    if (options.extraEventChannel)
        s->m_extraEvents = &s->m_engine->addEventConsumer();
    const QString plantNote = plantNotUsedNote(config, s->m_info);

    // The monitors (core/sample_monitor.h): their columns follow the device's.
    std::vector<std::string> extraNames = s->m_info.extraColumns;
    auto addMonitor = [&](SampleMonitor &monitor, const QString &what) {
        if (extraNames.size() + monitor.columnCount() > static_cast<std::size_t>(kMaxExtra))
            refuse(QStringLiteral("%1: the run has %2 columns of its own: no room for %3 more "
                                  "(at most %4 in all)")
                       .arg(what)
                       .arg(extraNames.size())
                       .arg(monitor.columnCount())
                       .arg(kMaxExtra));
        for (int i = 0; i < monitor.columnCount(); ++i)
            extraNames.emplace_back(monitor.columnName(i));
        s->m_engine->addMonitor(&monitor);
    };
    if (options.health) {
        s->m_health = std::make_unique<AdaptationHealth>(healthSettingsFor(s->m_samplePeriod));
        addMonitor(*s->m_health, QStringLiteral("--health"));
    }
    if (options.twin) {
        if (std::abs(options.twin->params.samplePeriod - s->m_samplePeriod) >
            1e-9 * s->m_samplePeriod)
            refuse(QStringLiteral("--twin: the twin's plant.sample_period_s = %1 s differs from "
                                  "the run's %2 s")
                       .arg(options.twin->params.samplePeriod, 0, 'g', 6)
                       .arg(s->m_samplePeriod, 0, 'g', 6));
        try {
            s->m_twin = std::make_unique<SmaTwin>(*options.twin);
        } catch (const std::exception &e) {
            refuse(QStringLiteral("--twin: ") + QString::fromUtf8(e.what()));
        }
        addMonitor(*s->m_twin, QStringLiteral("--twin"));
    }
    Sample first;
    s->m_controller->fillSample(first);
    s->m_layout = layoutFor(first, extraNames, options.pacing.mode != Pacing::Mode::Fast);

    if (!options.streamUrl.isEmpty()) {
        std::string why;
        const std::optional<StreamTarget> target =
            parseStreamUrl(options.streamUrl.toStdString(), &why);
        if (!target)
            refuse(QString::fromStdString(why));
        StreamConfig sc;
        sc.target = *target;
        sc.rateHz = options.streamRateHz;
        sc.layout = s->m_layout;
        // A ring of its own, smaller than the recorder's: the stream thread drains it every 5 ms.
        s->m_stream = std::make_unique<SampleStream>(s->m_engine->addSampleConsumer(8192), sc);
        if (!s->m_stream->open(&why))
            refuse(QString::fromStdString(why));
    }
    if (!options.csvPath.isEmpty()) {
        RecorderConfig rc =
            recorderConfigFor(config, options, s->m_info, s->m_layout, s->m_samplePeriod);
        // A record that cannot be written is a fault: the run ends with the safe output.
        Engine *engine = s->m_engine.get();
        rc.onWriteError = [engine](const std::string &message) {
            engine->requestFault(message + "; outputs driven to the safe value");
        };
        s->m_recorder = std::make_unique<Recorder>(s->m_engine->addSampleConsumer(),
                                                   &s->m_engine->addEventConsumer(), rc);
        std::string why;
        if (!s->m_recorder->open(&why))
            refuse(QStringLiteral("--csv ") + options.csvPath + QStringLiteral(": ") +
                   QString::fromStdString(why));
    }
    if (!plantNote.isEmpty()) { // in the event log (and the GUI's) before the first sample
        EngineEvent ev;
        ev.kind = EngineEvent::Kind::Info;
        std::snprintf(ev.text, sizeof ev.text, "%s", plantNote.toStdString().c_str());
        s->m_engine->logEvent(ev);
    }
    return s;
}

RunSession::~RunSession()
{
    if (m_started && !m_finished)
        finish(nullptr);
}

bool RunSession::start(QString *error)
{
    if (m_recorder)
        m_recorder->start();
    if (const dev::Result r = m_device->activate(); !r) {
        if (error)
            *error = QStringLiteral("device ") + m_config.deviceType +
                     QStringLiteral(": activate failed: ") + QString::fromStdString(r.message);
        if (m_recorder)
            m_recorder->finish(nullptr); // an empty record (header only), not a stray .part
        m_finished = true;
        return false;
    }
    if (m_stream)
        m_stream->start();
    m_engine->start();
    m_started = true;
    return true;
}

int RunSession::poll(const std::function<void(const Sample &)> &onSample)
{
    if (!m_collector)
        return 0;
    // In place, a batch at a time: no copy of each sample, one release per batch.
    std::size_t n = 0;
    while (const std::size_t got = m_collector->consume(onSample, 4096))
        n += got;
    return static_cast<int>(n);
}

LoopOutcome RunSession::finish(QStringList *warnings)
{
    LoopOutcome outcome;
    if (m_finished)
        return outcome;
    m_finished = true;
    if (m_started) {
        m_engine->requestStop();
        for (;;) { // the collector may still be full in an unpaced run: keep it moving
            if (m_collector)
                while (m_collector->consume([](const Sample &) {})) {
                }
            if (!m_engine->running())
                break;
            std::this_thread::yield();
        }
        outcome = m_engine->wait();
    }
    if (m_stream)
        m_stream->finish(); // after the loop: an unpaced loop waits for every consumer
    m_device->deactivate();
    m_device->cleanup();
    if (m_recorder) {
        std::string error;
        if (!m_recorder->finish(&error) && warnings)
            warnings->append(QString::fromStdString(error));
    }
    return outcome;
}

} // namespace riasmc::app
