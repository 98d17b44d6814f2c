#pragma once
// The twin: the calibrated SMA plant (core/sma_calibration.h) run in the loop's shadow, fed the
// current the rig received, sample by sample, with a residual monitor. Columns:
//   y_twin      the twin's expected reading (smaExpectedReading) of its displacement
//   residual    y - y_twin
//   twin_alarm  1 while the monitor says the rig has left its model, else 0
// The monitor is a windowed threshold: the mean of the residual over the last windowSeconds
// against the band residualMean +- max(bandSigmas * residualStd, minBand), residualStd and
// residualMean being the calibration's residual statistics (the "calibration" section of the
// calibrated preset). Entering the alarm and leaving it (the mean back inside half the band
// for a whole window) are events; the monitor never acts on the output.
//
// Threading: construct off the loop; observe() real-time safe.

#include "core/sample_monitor.h"
#include "core/sma_plant.h"

#include <vector>

namespace riasmc {

struct SmaTwinSettings
{
    SmaParams params;           ///< the calibrated plant, with its initial state
    double residualStd = 3e-6;  ///< m, the calibration's residual std
    double residualMean = 0.0;  ///< m
    double bandSigmas = 8.0;    ///< the band in residual stds
    double minBand = 20e-6;     ///< m, the narrowest band
    double windowSeconds = 0.2; ///< s, the window of the mean
};

class SmaTwin final : public SampleMonitor
{
public:
    /// Throws std::invalid_argument when the plant parameters are invalid. Not RT safe.
    explicit SmaTwin(const SmaTwinSettings &settings);

    int columnCount() const override { return 3; }
    const char *columnName(int i) const override;
    const char *observe(Sample &sample) override;

    double band() const { return m_band; }
    bool alarm() const { return m_alarm; }
    long alarms() const { return m_alarms; }
    /// Time of the first alarm (s), or -1.
    double firstAlarm() const { return m_firstAlarm; }

private:
    SmaTwinSettings m_settings;
    SmaPlant m_plant;
    double m_band = 0.0;
    std::vector<double> m_window; ///< sized once: the residuals of the window
    std::size_t m_next = 0, m_count = 0;
    double m_sum = 0.0;
    bool m_alarm = false;
    long m_quiet = 0; ///< samples inside half the band while in alarm
    long m_alarms = 0;
    double m_firstAlarm = -1.0;
    char m_text[240] = {};
};

} // namespace riasmc
