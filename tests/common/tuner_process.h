#pragma once
// Test helpers: the real riasmc-tuner binary in a QProcess, and a device simulator program
// (riasmc-serial-sim, riasmc-ethercat-sim) running beside it for the length of a test.

#include <QElapsedTimer>
#include <QProcess>
#include <QString>
#include <QStringList>

namespace riasmc::test {

struct ProcessResult
{
    int code = -1; ///< exit code; -1: crashed or timed out
    QString out, err;
    qint64 elapsedMs = 0;
};

/// Any program to its end (the environment: this process's unless given).
inline ProcessResult runProgram(const QString &program, const QStringList &args,
                                int timeoutMs = 60000,
                                const QProcessEnvironment &env = QProcessEnvironment())
{
    QProcess p;
    p.setProgram(program);
    p.setArguments(args);
    if (!env.isEmpty())
        p.setProcessEnvironment(env);
    QElapsedTimer clock;
    clock.start();
    p.start();
    ProcessResult r;
    if (!p.waitForStarted(10000)) {
        r.err = program + QStringLiteral(": cannot start: ") + p.errorString();
        return r;
    }
    if (!p.waitForFinished(timeoutMs)) {
        p.kill();
        p.waitForFinished(2000);
        r.err = program + QStringLiteral(" timed out after %1 ms").arg(timeoutMs);
        return r;
    }
    r.elapsedMs = clock.elapsed();
    r.code = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
    r.out = QString::fromUtf8(p.readAllStandardOutput());
    r.err = QString::fromUtf8(p.readAllStandardError());
    return r;
}

inline ProcessResult runTuner(const QStringList &args, int timeoutMs = 60000)
{
    return runProgram(QStringLiteral(RIASMC_BIN_DIR "/riasmc-tuner"), args, timeoutMs);
}

/// A simulator program; killed (SIGTERM, then SIGKILL) when it goes out of scope.
class SimulatorProcess
{
public:
    SimulatorProcess() { m_process.setProcessChannelMode(QProcess::MergedChannels); }
    ~SimulatorProcess() { stop(); }
    SimulatorProcess(const SimulatorProcess &) = delete;
    SimulatorProcess &operator=(const SimulatorProcess &) = delete;

    /// Starts `program` and waits until a line of its output starts with `readyPrefix`;
    /// returns that line (empty on failure, with output() saying why).
    QString start(const QString &program, const QStringList &args, const QString &readyPrefix,
                  int timeoutMs = 5000)
    {
        m_process.setProgram(program);
        m_process.setArguments(args);
        m_process.start();
        if (!m_process.waitForStarted(timeoutMs))
            return {};
        QElapsedTimer clock;
        clock.start();
        while (clock.elapsed() < timeoutMs) {
            while (m_process.canReadLine()) {
                const QString line = QString::fromUtf8(m_process.readLine()).trimmed();
                m_output += line + QLatin1Char('\n');
                if (line.startsWith(readyPrefix))
                    return line;
            }
            if (m_process.state() != QProcess::Running)
                return {};
            m_process.waitForReadyRead(100);
        }
        return {};
    }

    void stop()
    {
        if (m_process.state() == QProcess::NotRunning)
            return;
        m_process.terminate();
        if (!m_process.waitForFinished(3000)) {
            m_process.kill();
            m_process.waitForFinished(2000);
        }
    }

    bool running() const { return m_process.state() == QProcess::Running; }
    /// Its process id (to freeze it with SIGSTOP, as a hung segment).
    qint64 pid() const { return m_process.processId(); }
    QString output()
    {
        m_output += QString::fromUtf8(m_process.readAll());
        return m_output;
    }

private:
    QProcess m_process;
    QString m_output;
};

} // namespace riasmc::test
