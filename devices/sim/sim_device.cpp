#include "devices/sim/sim_device.h"

#include "devices/sim/plant_factory.h"

#include <QJsonDocument>
#include <QJsonObject>

namespace riasmc::sim {

dev::DeviceInfo simDescription()
{
    dev::DeviceInfo info;
    info.name = "sim";
    info.displayName = "Simulated plant";
    info.version = "1.0";
    info.inputName = "y";
    info.outputName = "u";
    info.inputRange = {-1e300, 1e300};
    info.outputRange = {-1e300, 1e300};
    info.safeOutput = 0.0;
    info.settings.push_back(dev::makeSetting(
        "plant_json", "Plant (JSON of the preset's plant section)", dev::SettingSpec::Type::String,
        std::string(R"({"type":"paper-section5"})"), "",
        "type paper-section5 or sma, with its parameters (docs/presets.md)"));
    return info;
}

SimDevice::SimDevice() = default;
SimDevice::~SimDevice()
{
    cleanup();
}

dev::DeviceInfo SimDevice::info() const
{
    dev::DeviceInfo info = simDescription();
    if (!m_plant)
        return info;
    info.displayName = std::string("Simulated plant: ") + m_plant->typeName();
    info.inputUnit = m_plant->outputUnit();
    info.outputUnit = m_plant->inputUnit();
    info.samplePeriods = {m_plant->samplePeriod()};
    if (std::string(m_plant->typeName()) == "sma") {
        info.inputName = "displacement";
        info.outputName = "current";
        info.outputRange = {0.0, 0.4};
    }
    for (int i = 0; i < m_plant->extraCount() && i < dev::kMaxDeviceExtra; ++i)
        info.extraColumns.emplace_back(m_plant->extraName(i));
    return info;
}

dev::DeviceStats SimDevice::stats() const
{
    dev::DeviceStats s;
    s.framesReceived = m_reads;
    s.framesSent = m_writes;
    return s;
}

dev::Result SimDevice::doConfigure(const dev::Settings &settings)
{
    const auto it = settings.find("plant_json");
    const std::string json = it != settings.end() ? std::get<std::string>(it->second) : "{}";
    QJsonParseError perr{};
    const QJsonDocument doc = QJsonDocument::fromJson(QByteArray::fromStdString(json), &perr);
    if (perr.error != QJsonParseError::NoError || !doc.isObject())
        return dev::Result::failure("device.plant_json: not a JSON object (" +
                                    perr.errorString().toStdString() + ")");
    QString error;
    m_plant = makePlant(doc.object(), &error);
    if (!m_plant)
        return dev::Result::failure(error.toStdString());
    return dev::Result::success();
}

dev::Result SimDevice::doActivate()
{
    return dev::Result::success();
}

dev::Result SimDevice::doDeactivate()
{
    return dev::Result::success();
}

void SimDevice::doCleanup()
{
    m_plant.reset();
}

dev::IoStatus SimDevice::doRead(double, dev::Measurement &out)
{
    out.y = m_plant->output();
    out.deviceTime = m_plant->time();
    const int n =
        m_plant->extraCount() < dev::kMaxDeviceExtra ? m_plant->extraCount() : dev::kMaxDeviceExtra;
    out.nExtra = n;
    for (int i = 0; i < n; ++i)
        out.extra[i] = m_plant->extraValue(i);
    ++m_reads;
    return dev::IoStatus::Ok;
}

dev::IoStatus SimDevice::doWrite(double, double u)
{
    m_plant->advance(u);
    ++m_writes;
    return dev::IoStatus::Ok;
}

} // namespace riasmc::sim
