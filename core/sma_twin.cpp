#include "core/sma_twin.h"

#include "core/sma_calibration.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace riasmc {

namespace {

SmaParams twinPlant(SmaParams p)
{
    p = smaDeterministic(p);
    p.noiseStd = 0.0;
    p.quantBits = 0;
    p.sensorZero = 0.0;
    p.sensorOffset = -0.5;
    p.sensorStroke = 1.0;
    return p;
}

} // namespace

SmaTwin::SmaTwin(const SmaTwinSettings &settings)
    : m_settings(settings), m_plant(twinPlant(settings.params))
{
    m_band = std::max(settings.bandSigmas * settings.residualStd, settings.minBand);
    const double ts = settings.params.samplePeriod;
    m_window.assign(
        static_cast<std::size_t>(std::max(1.0, std::round(settings.windowSeconds / ts))), 0.0);
}

const char *SmaTwin::columnName(int i) const
{
    static const char *const names[] = {"y_twin", "residual", "twin_alarm"};
    return i >= 0 && i < 3 ? names[i] : "";
}

const char *SmaTwin::observe(Sample &sample)
{
    const double yTwin = smaExpectedReading(m_settings.params, m_plant.trueState().x);
    const double residual = sample.y - yTwin;
    m_plant.advance(sample.u);

    const double r = std::isfinite(residual) ? residual - m_settings.residualMean : 0.0;
    if (m_count == m_window.size())
        m_sum -= m_window[m_next];
    else
        ++m_count;
    m_window[m_next] = r;
    m_sum += r;
    m_next = (m_next + 1) % m_window.size();
    const double mean = m_sum / static_cast<double>(m_count);

    const char *event = nullptr;
    if (!m_alarm && m_count == m_window.size() && std::abs(mean) > m_band) {
        m_alarm = true;
        m_quiet = 0;
        ++m_alarms;
        if (m_firstAlarm < 0.0)
            m_firstAlarm = sample.t;
        std::snprintf(m_text, sizeof m_text,
                      "twin: the rig has left its model: residual %.1f um over %.2f s, beyond "
                      "the band +-%.1f um (a load changed, the wire slipped, the sensor?); "
                      "the output is not touched",
                      mean * 1e6, m_settings.windowSeconds, m_band * 1e6);
        event = m_text;
    } else if (m_alarm) {
        m_quiet = std::abs(mean) < 0.5 * m_band ? m_quiet + 1 : 0;
        if (m_quiet >= static_cast<long>(m_window.size())) {
            m_alarm = false;
            std::snprintf(m_text, sizeof m_text,
                          "twin: the residual is back inside the band +-%.1f um", m_band * 1e6);
            event = m_text;
        }
    }
    const double values[3] = {yTwin, residual, m_alarm ? 1.0 : 0.0};
    for (int i = 0; i < 3 && sample.nExtra < kMaxExtra; ++i)
        sample.extra[sample.nExtra++] = values[i];
    return event;
}

} // namespace riasmc
