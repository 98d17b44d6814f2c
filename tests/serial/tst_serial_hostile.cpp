// `riasmc-tuner run` against a HOSTILE device on a real pseudo-terminal (hostile_device.h):
// invalid measurements, control characters in its texts, sequence jumps, ACKs of the wrong
// type. What the tool writes is read back by the test's CSV reader.
#include "../common/csv_reader.h"
#include "../common/tuner_process.h"
#include "hostile_device.h"

#include <QFile>
#include <QTemporaryDir>
#include <QtTest>

#include <cmath>
#include <limits>

using namespace riasmc::test;
using serialtest::HostileDevice;

namespace {

QStringList runArgs(const QString &port, const QString &csv, double duration)
{
    // The device's watchdog at 1 s: these runs are about the data, on a loaded machine.
    return {"run",
            "--preset",
            "sma-setpoint-500g",
            "--set",
            "device.type=serial",
            "--set",
            "device.port=" + port,
            "--set",
            "device.watchdog_ms=1000",
            "--set",
            QStringLiteral("scenario.duration_s=%1").arg(duration),
            "--pace",
            "realtime",
            "--csv",
            csv};
}

int countFlag(const CsvTable &t, const QString &flag)
{
    const int c = t.column("flags");
    int n = 0;
    for (const QStringList &row : t.rows)
        n += row[c].split('|').contains(flag) ? 1 : 0;
    return n;
}

QString readAll(const QString &path)
{
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly))
        return {};
    return QString::fromUtf8(f.readAll());
}

bool hasControlCharacters(const QString &text)
{
    for (const QChar c : text)
        if (c == QChar(0x1b) || c == QChar(0x07) || c == QChar('\r'))
            return true;
    return false;
}

/// Measurement values of the SMA rig: a displacement near 0 m inside INFO's range.
void smaLike(HostileDevice &d)
{
    d.info.inputMin = -0.005f;
    d.info.inputMax = 0.02f;
    d.info.outputMin = 0.0f;
    d.info.outputMax = 0.4f;
}

} // namespace

class TestSerialHostile : public QObject
{
    Q_OBJECT
    QTemporaryDir m_dir;

private slots:
    void nanAndOutOfRangeMeasurementsAreRejectedNotEstimated()
    {
        HostileDevice d;
        smaLike(d);
        d.value = [](std::uint32_t n) {
            if (n >= 60 && n < 63)
                return std::numeric_limits<float>::quiet_NaN();
            if (n == 90)
                return 5.0f; // far outside INFO's [-0.005, 0.02] m
            return 0.001f;
        };
        std::string error;
        QVERIFY2(d.start(&error), error.c_str());
        const QString csv = m_dir.filePath("nan.csv");
        const ProcessResult r = runTuner(runArgs(QString::fromStdString(d.slavePath()), csv, 1.5));
        QVERIFY2(r.code == 0, qPrintable(r.err + r.out));
        const CsvTable t = readCsvFile(csv);
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        // Each invalid value reached the loop at most once; the cycle can miss one that was
        // overwritten by the next measurement before it ran, so at least one per kind.
        const int rejected = countFlag(t, "rejected_input");
        QVERIFY2(rejected >= 1 && rejected <= 4, qPrintable(QString::number(rejected)));
        // Never an input to the estimator: y and every estimate finite on every row, and
        // the controller never stuck holding its input.
        for (int i = 0; i < t.rows.size(); ++i)
            for (const char *c : {"y", "u", "b1", "a1", "sigma_hat"}) {
                if (t.column(c) < 0)
                    continue;
                bool ok = false;
                const double v = t.number(i, c, &ok);
                QVERIFY2(ok && std::isfinite(v) && std::abs(v) < 1e6,
                         qPrintable(QString("row %1 %2").arg(i).arg(c)));
            }
        QVERIFY(countFlag(t, "input_held") < 10);
        const QString events = readAll(m_dir.filePath("nan.events.csv"));
        QVERIFY2(events.contains("measurement rejected"), qPrintable(events));
    }

    void aStreamOfNanTripsTheWatchdogAndExits3()
    {
        HostileDevice d;
        smaLike(d);
        d.value = [](std::uint32_t n) {
            return n < 60 ? 0.001f : std::numeric_limits<float>::quiet_NaN();
        };
        std::string error;
        QVERIFY2(d.start(&error), error.c_str());
        const QString csv = m_dir.filePath("flood.csv");
        const ProcessResult r = runTuner(runArgs(QString::fromStdString(d.slavePath()), csv, 5.0));
        QCOMPARE(r.code, 3);
        QVERIFY2(r.err.contains("watchdog"), qPrintable(r.err));
        const CsvTable t = readCsvFile(csv);
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QVERIFY(t.rows.back()[t.column("flags")].contains("safe_output"));
        QCOMPARE(t.number(t.rows.size() - 1, "u"), 0.0);
        for (int i = 0; i + 1 < t.rows.size(); ++i) // the fault row has no estimate
            QVERIFY(std::isfinite(t.number(i, "b1")));
    }

    void controlCharactersInDeviceTextNeverReachFilesOrTheTerminal()
    {
        HostileDevice d;
        smaLike(d);
        std::snprintf(d.info.name, sizeof d.info.name, "%s", "ev\r\nil\x1b[2J\x07");
        std::snprintf(d.info.inputUnit, sizeof d.info.inputUnit, "%s", "m\x1b");
        std::string error;
        QVERIFY2(d.start(&error), error.c_str());
        const QString csv = m_dir.filePath("names.csv");
        const ProcessResult r = runTuner(runArgs(QString::fromStdString(d.slavePath()), csv, 0.5));
        QVERIFY2(r.code == 0, qPrintable(r.err + r.out));
        QVERIFY2(!hasControlCharacters(r.out + r.err), qPrintable(r.out + r.err));
        const QString text = readAll(csv);
        QVERIFY2(!hasControlCharacters(text), qPrintable(text.left(2000)));
        // The device's name is in the metadata sidecar, escaped (JSON doubles the backslash).
        const QString meta = readAll(metaPathFor(csv));
        QVERIFY2(!hasControlCharacters(meta), qPrintable(meta.left(2000)));
        QVERIFY2(QString(meta)
                     .replace(QLatin1String("\\\\"), QLatin1String("\\"))
                     .contains("ev\\x0d\\x0ail\\x1b[2J\\x07"),
                 qPrintable(meta.left(2000)));
        const CsvTable t = readCsvFile(csv);
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        // Every line is a comment, the header or a data row: the name split none.
        for (const QString &line : text.split('\n', Qt::SkipEmptyParts))
            QVERIFY2(line.startsWith('#') || line.startsWith("k,") || line.at(0).isDigit(),
                     qPrintable(line));

        // An ERROR text with ESC and BEL, answering ARM: refused, printable.
        HostileDevice e;
        smaLike(e);
        e.refuseType = riasmc::serial::kMsgArm;
        e.refuseText = "no\x1b]0;pwned\x07 way";
        QVERIFY2(e.start(&error), error.c_str());
        const ProcessResult r2 = runTuner(
            runArgs(QString::fromStdString(e.slavePath()), m_dir.filePath("err.csv"), 0.5));
        QCOMPARE(r2.code, 3);
        QVERIFY2(r2.err.contains("no\\x1b]0;pwned\\x07 way"), qPrintable(r2.err));
        QVERIFY2(!hasControlCharacters(r2.out + r2.err), qPrintable(r2.err));
    }

    void sequenceJumpsDoNotCountAsMillionsOfLostFrames()
    {
        HostileDevice d;
        smaLike(d);
        d.seq = [](std::uint32_t n) {
            return static_cast<std::uint16_t>(n < 40 ? n + 1 : (n * 7919u + 13u) % 65536u);
        };
        std::string error;
        QVERIFY2(d.start(&error), error.c_str());
        const QString csv = m_dir.filePath("jumps.csv");
        const ProcessResult r = runTuner(runArgs(QString::fromStdString(d.slavePath()), csv, 1.0));
        QVERIFY2(r.code == 0 || r.code == 3, qPrintable(r.err));
        const CsvTable t = readCsvFile(csv);
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        const double lost = t.number(t.rows.size() - 1, "serial_lost");
        // 200 measurements a second: the device clock says none was lost.
        QVERIFY2(lost <= 400, qPrintable(QString::number(lost)));
    }

    // A strict device compares its output range in binary32, as the protocol says: the
    // controller saturates at 0.4 A, which reaches it as 0.4f (0.40000000596), its limit;
    // never a value beyond the limit, never a CLAMPED status in the record.
    void saturatedOutputsReachAStrictDeviceInsideItsRange()
    {
        HostileDevice d;
        smaLike(d);
        d.value = [](std::uint32_t) { return -0.004f; }; // far below the set-point: u saturates
        std::string error;
        QVERIFY2(d.start(&error), error.c_str());
        const QString csv = m_dir.filePath("strict.csv");
        const ProcessResult r = runTuner(runArgs(QString::fromStdString(d.slavePath()), csv, 1.5));
        QVERIFY2(r.code == 0, qPrintable(r.err + r.out));
        qInfo("strict device: %u outputs, %u at the limit 0.4f, %u out of range",
              d.outputsReceived(), d.outputsAtMax(), d.outputsOutOfRange());
        QVERIFY(d.outputsReceived() > 100);
        QVERIFY2(d.outputsAtMax() > 50, "the controller saturates at the upper limit");
        QCOMPARE(d.outputsOutOfRange(), 0u);
        const CsvTable t = readCsvFile(csv);
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        int saturated = 0;
        for (int i = 0; i < t.rows.size(); ++i) {
            const auto status = static_cast<unsigned>(t.number(i, "device_status"));
            QVERIFY2(!(status & riasmc::serial::kStatusClamped), qPrintable(QString::number(i)));
            saturated += std::abs(t.number(i, "u") - 0.4) < 1e-6 ? 1 : 0;
        }
        QVERIFY2(saturated > 50, qPrintable(QString::number(saturated)));
    }

    void anAckOfTheWrongTypeIsRefused()
    {
        HostileDevice d;
        smaLike(d);
        d.ackedType = [](std::uint8_t t) {
            return t == riasmc::serial::kMsgSetRate ? std::uint8_t(riasmc::serial::kMsgArm) : t;
        };
        std::string error;
        QVERIFY2(d.start(&error), error.c_str());
        const ProcessResult r = runTuner(
            runArgs(QString::fromStdString(d.slavePath()), m_dir.filePath("ack.csv"), 0.5));
        QCOMPARE(r.code, 3);
        QVERIFY2(r.err.contains("SET_RATE") && r.err.contains("ACK of ARM"), qPrintable(r.err));
        QVERIFY(!d.armed());
    }
};

QTEST_GUILESS_MAIN(TestSerialHostile)
#include "tst_serial_hostile.moc"
