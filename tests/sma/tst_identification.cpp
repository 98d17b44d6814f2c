// ARX identification (core/identification.h): RLS and batch LS recover a known model, the fit
// report means what it says, the PRBS and the SMA excitation behave, malformed CSV files give
// errors naming the line and the column.

#include "core/identification.h"

#include <QTemporaryDir>
#include <QtTest>

#include <Eigen/Dense>

#include <cmath>
#include <fstream>
#include <random>

using namespace riasmc;

namespace {

// A known, stable ARX(2, 2) system: A = 1 - 1.5 z^-1 + 0.7 z^-2 (poles 0.75 +- 0.37i,
// |p| = 0.837), B = 1.0 + 0.5 z^-1 (zero at -0.5).
const std::vector<double> kTheta = {1.0, 0.5, -1.5, 0.7};

// y(k) = phi(k)^T theta + w(k), w white Gaussian (equation error: LS is unbiased).
void simulateArx(const std::vector<double> &theta, int na, int nb, int n, double noiseStd,
                 unsigned seed, std::vector<double> &u, std::vector<double> &y)
{
    std::mt19937 gen(seed);
    std::normal_distribution<double> w(0.0, 1.0);
    u = prbsSequence(n, 3, seed);
    for (double &v : u)
        v += 0.3 * w(gen); // PRBS plus a little coloured-free noise: rich excitation
    y.assign(static_cast<std::size_t>(n), 0.0);
    for (int k = 0; k < n; ++k) {
        double v = noiseStd * w(gen);
        for (int i = 0; i < nb; ++i)
            if (k - 1 - i >= 0)
                v += theta[static_cast<std::size_t>(i)] * u[static_cast<std::size_t>(k - 1 - i)];
        for (int i = 0; i < na; ++i)
            if (k - 1 - i >= 0)
                v -= theta[static_cast<std::size_t>(nb + i)] *
                     y[static_cast<std::size_t>(k - 1 - i)];
        y[static_cast<std::size_t>(k)] = v;
    }
}

// The standard deviations of the LS estimate, sigma^2 (Phi^T Phi)^-1, from the data itself.
std::vector<double> lsStd(const std::vector<double> &u, const std::vector<double> &y, int na,
                          int nb, double noiseStd)
{
    const int n0 = std::max(na, nb);
    const int rows = static_cast<int>(u.size()) - n0;
    Eigen::MatrixXd phi(rows, na + nb);
    for (int k = n0; k < static_cast<int>(u.size()); ++k) {
        for (int i = 0; i < nb; ++i)
            phi(k - n0, i) = u[static_cast<std::size_t>(k - 1 - i)];
        for (int i = 0; i < na; ++i)
            phi(k - n0, nb + i) = -y[static_cast<std::size_t>(k - 1 - i)];
    }
    const Eigen::MatrixXd cov = noiseStd * noiseStd * (phi.transpose() * phi).inverse();
    std::vector<double> out;
    for (int i = 0; i < na + nb; ++i)
        out.push_back(std::sqrt(cov(i, i)));
    return out;
}

QString writeFile(const QTemporaryDir &dir, const char *name, const std::string &text)
{
    const QString path = dir.filePath(name);
    std::ofstream out(path.toStdString(), std::ios::binary);
    out << text;
    return path;
}

} // namespace

class TestIdentification : public QObject
{
    Q_OBJECT

private slots:
    void noiseFreeDataGiveTheExactModel();
    void noisyDataWithinFourStandardErrors();
    void rlsConvergesFromAWrongStart();
    void higherOrderAndMeansRemoval();
    void fitReportMeansWhatItSays();
    void badInputIsRefused();
    void prbsIsBinaryBalancedAndSeeded();
    void smaExcitationGivesAStableUsefulModel();
    void csvReadsHeaderedAndBareFiles();
    void csvErrorsNameLineAndColumn_data();
    void csvErrorsNameLineAndColumn();
};

void TestIdentification::noiseFreeDataGiveTheExactModel()
{
    std::vector<double> u, y;
    simulateArx(kTheta, 2, 2, 2000, 0.0, 1, u, y);
    std::vector<double> batch, rls;
    std::string err;
    QVERIFY2(identifyArxBatch(u, y, 2, 2, batch, &err), err.c_str());
    RlsOptions opt;
    opt.p0 = 1e8;
    QVERIFY2(identifyArxRls(u, y, 2, 2, opt, rls, &err), err.c_str());
    for (std::size_t i = 0; i < kTheta.size(); ++i) {
        // Batch LS on exact data: rounding only (QR, condition number of Phi ~ 1e2).
        QVERIFY2(std::fabs(batch[i] - kTheta[i]) < 1e-10, qPrintable(QString::number(batch[i])));
        // RLS is LS regularised by P(0)^-1 = 1e-8 I against Phi^T Phi ~ 2000 I: relative bias
        // ~ 1e-8/2000, plus the rounding of the recursion; 1e-7 is generous for both.
        QVERIFY2(std::fabs(rls[i] - kTheta[i]) < 1e-7, qPrintable(QString::number(rls[i])));
    }
}

void TestIdentification::noisyDataWithinFourStandardErrors()
{
    const double noise = 0.05;
    for (unsigned seed = 1; seed <= 5; ++seed) {
        std::vector<double> u, y;
        simulateArx(kTheta, 2, 2, 3000, noise, seed, u, y);
        std::vector<double> batch, rls;
        std::string err;
        QVERIFY(identifyArxBatch(u, y, 2, 2, batch, &err));
        QVERIFY(identifyArxRls(u, y, 2, 2, RlsOptions(), rls, &err));
        const std::vector<double> sd = lsStd(u, y, 2, 2, noise);
        for (std::size_t i = 0; i < kTheta.size(); ++i) {
            // Unbiased with covariance sigma^2 (Phi^T Phi)^-1: 4 standard errors fail with
            // probability ~6e-5 per coefficient for a correct estimator.
            QVERIFY2(std::fabs(batch[i] - kTheta[i]) < 4.0 * sd[i],
                     qPrintable(QString("seed %1 theta[%2] = %3 (sd %4)")
                                    .arg(seed)
                                    .arg(i)
                                    .arg(batch[i])
                                    .arg(sd[i])));
            // RLS with P(0) = 1e6 I is the same LS up to a 1e-6 regularisation.
            QVERIFY(std::fabs(rls[i] - batch[i]) < 1e-3 * sd[i] + 1e-9);
        }
        // And the noise really moved the estimate (the test would notice an echo of kTheta).
        double dist = 0.0;
        for (std::size_t i = 0; i < kTheta.size(); ++i)
            dist += std::fabs(batch[i] - kTheta[i]);
        QVERIFY(dist > 0.0);
    }
}

void TestIdentification::rlsConvergesFromAWrongStart()
{
    std::vector<double> u, y;
    simulateArx(kTheta, 2, 2, 4000, 0.02, 9, u, y);
    RlsOptions opt;
    opt.theta0 = {-1.0, 2.0, 0.5, -0.3};
    opt.p0 = 100.0;
    std::vector<double> rls;
    std::string err;
    QVERIFY(identifyArxRls(u, y, 2, 2, opt, rls, &err));
    const std::vector<double> sd = lsStd(u, y, 2, 2, 0.02);
    for (std::size_t i = 0; i < kTheta.size(); ++i) {
        // The prior's pull is (P0^-1 + Phi^T Phi)^-1 P0^-1 (theta0 - theta): ~1e-5 here, far
        // below 4 standard errors (~1e-3).
        QVERIFY2(std::fabs(rls[i] - kTheta[i]) < 4.0 * sd[i] + 1e-4,
                 qPrintable(QString::number(rls[i])));
    }
    // The forgetting factor is accepted and still converges on a stationary system.
    opt.forgetting = 0.995;
    QVERIFY(identifyArxRls(u, y, 2, 2, opt, rls, &err));
    for (std::size_t i = 0; i < kTheta.size(); ++i)
        QVERIFY(std::fabs(rls[i] - kTheta[i]) < 0.1); // ~200-sample memory: sd ~ 0.01
}

void TestIdentification::higherOrderAndMeansRemoval()
{
    // ARX(3, 1) with an operating point: y0 A(1) = u0 B(1) + c, so the raw data has an offset
    // the ARX cannot represent; removing the means recovers theta.
    const std::vector<double> theta = {0.4, -0.9, 0.26, -0.024}; // A = (1-0.2z)(1-0.3z)(1-0.4z)
    std::vector<double> u, y;
    simulateArx(theta, 3, 1, 3000, 0.0, 4, u, y);
    for (double &v : y)
        v += 0.5; // an output offset (sensor zero elsewhere)
    IdentificationOptions opt;
    opt.na = 3;
    opt.nb = 1;
    opt.removeMeans = true;
    IdentificationResult res;
    std::string err;
    QVERIFY2(identifyArx(u, y, opt, res, &err), err.c_str());
    QVERIFY(res.batch.meansRemoved);
    // Centring with the sample means is exact up to the record's edge terms: the constant
    // B(1) u_mean - A(1) y_mean left over is O(max|y| / N), N = 3000, so ~1e-3.
    double withRemoval = 0.0;
    for (std::size_t i = 0; i < theta.size(); ++i)
        withRemoval = std::max(withRemoval, std::fabs(res.batch.theta[i] - theta[i]));
    QVERIFY2(withRemoval < 1e-3, qPrintable(QString::number(withRemoval)));
    // Without the removal the offset (0.5 A(1) = 0.17 per sample, unmodelled) biases the
    // estimate by much more.
    opt.removeMeans = false;
    QVERIFY(identifyArx(u, y, opt, res, &err));
    QVERIFY(!res.batch.meansRemoved);
    double without = 0.0;
    for (std::size_t i = 0; i < theta.size(); ++i)
        without = std::max(without, std::fabs(res.batch.theta[i] - theta[i]));
    QVERIFY2(without > 10.0 * withRemoval,
             qPrintable(QString("%1 vs %2").arg(without).arg(withRemoval)));
}

void TestIdentification::fitReportMeansWhatItSays()
{
    std::vector<double> u, y;
    const double noise = 0.05;
    simulateArx(kTheta, 2, 2, 4000, noise, 3, u, y);
    ArxFit fit;
    std::string err;
    QVERIFY(evaluateArxFit(u, y, 2, 2, kTheta, fit, &err));
    // With the true theta the one-step error is the noise itself: its RMSE estimates sigma
    // within a few % for 4000 samples (relative sd 1/sqrt(2N) ~ 1.1 %).
    QVERIFY2(std::fabs(fit.predictionRmse - noise) < 0.05 * noise,
             qPrintable(QString::number(fit.predictionRmse)));
    // The free run accumulates the noise through 1/A: larger than one step.
    QVERIFY(fit.simulationRmse > fit.predictionRmse);
    QCOMPARE(fit.samplesUsed, 4000 - 2);
    // Poles: roots of z^2 - 1.5 z + 0.7; zero: root of z + 0.5.
    QCOMPARE(static_cast<int>(fit.poles.size()), 2);
    for (const auto &p : fit.poles) {
        const std::complex<double> r = p * p - 1.5 * p + 0.7;
        QVERIFY(std::abs(r) < 1e-12);
        QVERIFY(std::fabs(std::abs(p) - std::sqrt(0.7)) < 1e-12);
    }
    QCOMPARE(static_cast<int>(fit.zeros.size()), 1);
    QVERIFY(std::abs(fit.zeros[0] - std::complex<double>(-0.5, 0.0)) < 1e-12);
    // A wrong theta predicts worse.
    ArxFit worse;
    QVERIFY(evaluateArxFit(u, y, 2, 2, {1.0, 0.4, -1.5, 0.7}, worse, &err));
    QVERIFY(worse.predictionRmse > fit.predictionRmse);
}

void TestIdentification::badInputIsRefused()
{
    std::vector<double> u(100, 1.0), y(100, 2.0), theta;
    std::string err;
    QVERIFY(!identifyArxBatch(u, y, 2, 2, theta, &err));
    QVERIFY2(QString::fromStdString(err).contains("persistently"), err.c_str());
    QVERIFY(!identifyArxBatch(u, y, 0, 2, theta, &err));
    QVERIFY2(QString::fromStdString(err).contains("na = 0"), err.c_str());
    QVERIFY(!identifyArxBatch(u, y, 2, 7, theta, &err));
    QVERIFY2(QString::fromStdString(err).contains("nb = 7"), err.c_str());
    std::vector<double> shortY(99, 0.0);
    QVERIFY(!identifyArxBatch(u, shortY, 2, 2, theta, &err));
    QVERIFY2(QString::fromStdString(err).contains("99"), err.c_str());
    RlsOptions opt;
    opt.forgetting = 1.5;
    QVERIFY(!identifyArxRls(u, y, 2, 2, opt, theta, &err));
    QVERIFY2(QString::fromStdString(err).contains("forgetting"), err.c_str());
    opt = RlsOptions();
    opt.theta0 = {1.0};
    QVERIFY(!identifyArxRls(u, y, 2, 2, opt, theta, &err));
    QVERIFY2(QString::fromStdString(err).contains("theta0"), err.c_str());
}

void TestIdentification::prbsIsBinaryBalancedAndSeeded()
{
    const std::vector<double> a = prbsSequence(40000, 4, 11);
    const std::vector<double> b = prbsSequence(40000, 4, 11);
    const std::vector<double> c = prbsSequence(40000, 4, 12);
    QCOMPARE(a, b);
    QVERIFY(a != c);
    double mean = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) {
        QVERIFY(a[k] == 1.0 || a[k] == -1.0);
        if (k % 4 != 0)
            QCOMPARE(a[k], a[k - 1]); // held for switchSamples
        mean += a[k];
    }
    // 10000 bits of an m-sequence: balanced to ~1/sqrt(10000) = 1 % (4 sd: 0.04).
    QVERIFY(std::fabs(mean / 40000.0) < 0.04);
}

void TestIdentification::smaExcitationGivesAStableUsefulModel()
{
    SmaParams p;
    SmaExcitation ex;
    std::vector<double> u, y;
    std::string err;
    QVERIFY2(exciteSmaPlant(p, ex, u, y, &err), err.c_str());
    QCOMPARE(static_cast<long>(u.size()), std::lround(ex.duration / p.samplePeriod));
    for (double v : u)
        QVERIFY(std::fabs(std::fabs(v - ex.bias) - ex.amplitude) < 1e-12);
    IdentificationOptions opt;
    opt.removeMeans = true;
    IdentificationResult res;
    QVERIFY2(identifyArx(u, y, opt, res, &err), err.c_str());
    // The excitation moves the wire (it is inside the transformation band).
    double lo = y[0], hi = y[0];
    for (double v : y) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    QVERIFY2(hi - lo > 0.5e-3, qPrintable(QString("range %1 m").arg(hi - lo)));
    // A useful model predicts one step far better than "y(k) = y(k-1)".
    double naive = 0.0;
    for (std::size_t k = 2; k < y.size(); ++k)
        naive += (y[k] - y[k - 1]) * (y[k] - y[k - 1]);
    naive = std::sqrt(naive / static_cast<double>(y.size() - 2));
    QVERIFY2(res.batch.predictionRmse < 0.9 * naive,
             qPrintable(QString("%1 vs %2").arg(res.batch.predictionRmse).arg(naive)));
    // Positive static gain (more current, more contraction): B(1)/A(1) > 0.
    const auto &t = res.batch.theta;
    QVERIFY((t[0] + t[1]) / (1.0 + t[2] + t[3]) > 0.0);
    // Invalid settings are refused with the name.
    ex.amplitude = 1.0;
    QVERIFY(!exciteSmaPlant(p, ex, u, y, &err));
    QVERIFY2(QString::fromStdString(err).contains("amplitude"), err.c_str());
}

void TestIdentification::csvReadsHeaderedAndBareFiles()
{
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    std::vector<double> u, y;
    std::string err;
    const QString run =
        writeFile(dir, "run.csv",
                  "# a recorded run\nk,t,y_ref,y,u,flags\n"
                  "0,0,0.005,0.001,0.3,\n1,0.005,0.005,0.0011,0.31,\"clamped,held\"\n"
                  "\n2,0.01,0.005,1.2e-3,0.32,\r\n");
    QVERIFY2(readUyCsv(run.toStdString(), u, y, &err), err.c_str());
    QCOMPARE(u, (std::vector<double>{0.3, 0.31, 0.32}));
    QCOMPARE(y, (std::vector<double>{0.001, 0.0011, 1.2e-3}));
    // A file without a header is read only when both columns are given by number.
    const QString bare = writeFile(dir, "bare.csv", "0.1, 2\n0.2,3\n");
    QVERIFY(!readUyCsv(bare.toStdString(), u, y, &err));
    QVERIFY2(QString::fromStdString(err).contains("line 1: the first line is data"), err.c_str());
    QVERIFY2(readUyCsv(bare.toStdString(), "1", "2", u, y, &err), err.c_str());
    QCOMPARE(u, (std::vector<double>{0.1, 0.2}));
    QCOMPARE(y, (std::vector<double>{2.0, 3.0}));
    // A directory is not "an empty file"; an endless line is refused at its bound.
    QVERIFY(!readUyCsv(dir.path().toStdString(), u, y, &err));
    QVERIFY2(QString::fromStdString(err).contains("is a directory"), err.c_str());
    // A device such as /dev/zero is no recording: refused before a byte is read.
    QVERIFY(!readUyCsv("/dev/zero", u, y, &err));
    QVERIFY2(QString::fromStdString(err).contains("is not a regular file"), err.c_str());
    // A line without end in a regular file is refused at its bound.
    {
        QFile longLine(dir.filePath("long.csv"));
        QVERIFY(longLine.open(QIODevice::WriteOnly));
        longLine.write(QByteArray(1100 * 1024, 'x'));
    }
    QVERIFY(!readUyCsv(dir.filePath("long.csv").toStdString(), u, y, &err));
    QVERIFY2(QString::fromStdString(err).contains("line 1 is longer than 1024 KiB"), err.c_str());
}

void TestIdentification::csvErrorsNameLineAndColumn_data()
{
    QTest::addColumn<QString>("text");
    QTest::addColumn<QString>("expected");
    QTest::newRow("empty file") << ""
                                << "line 1, column 1: the file is empty";
    QTest::newRow("only comments") << "# nothing\n\n"
                                   << "the file is empty";
    QTest::newRow("no u column") << "k,y\n0,1\n"
                                 << "line 1: the header has no column named 'u'";
    QTest::newRow("no y column") << "u,yy\n0,1\n"
                                 << "no column named 'y'";
    QTest::newRow("text in a number") << "u,y\n0.1,0.2\n0.3,abc\n"
                                      << "line 3, column 2: 'abc' is not a number";
    QTest::newRow("text in u") << "y,u\n0.1,0.2\n0.3,1e\n"
                               << "line 3, column 2: '1e'";
    QTest::newRow("missing column") << "t,u,y\n0,0.1,0.2\n1,0.3\n"
                                    << "line 3, column 3: missing column y";
    QTest::newRow("empty field") << "u,y\n0.1,\n"
                                 << "line 2, column 2: '' is not a number";
    QTest::newRow("header only") << "u,y\n"
                                 << "no data rows";
    QTest::newRow("bare one column") << "0.1\n0.2\n"
                                     << "line 1: the first line is data";
    QTest::newRow("extra field") << "k,u,y\n0,0.1,0.2\n1,0.3,0.4,5\n"
                                 << "line 3, column 4: 4 fields where the header has 3";
    QTest::newRow("not finite") << "u,y\n0.1,inf\n"
                                << "line 2, column 2";
}

void TestIdentification::csvErrorsNameLineAndColumn()
{
    QFETCH(QString, text);
    QFETCH(QString, expected);
    QTemporaryDir dir;
    const QString path = writeFile(dir, "bad.csv", text.toStdString());
    std::vector<double> u, y;
    std::string err;
    QVERIFY(!readUyCsv(path.toStdString(), u, y, &err));
    QVERIFY2(QString::fromStdString(err).contains(expected), err.c_str());
    QVERIFY(!readUyCsv(dir.filePath("missing.csv").toStdString(), u, y, &err));
    QVERIFY(QString::fromStdString(err).contains("cannot open"));
}

QTEST_GUILESS_MAIN(TestIdentification)
#include "tst_identification.moc"
