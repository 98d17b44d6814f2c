// The adaptation's health (core/adaptation_health.h): each figure against a signal whose value
// is known, each warning raised and cleared with its reason, the eigenvalue against Eigen's,
// and a real RIASMC loop: starved on a constant reference, healthy on a square wave.
#include "core/adaptation_health.h"
#include "core/riasmc_controller.h"
#include "core/section5_plant.h"

#include <Eigen/Eigenvalues>
#include <QtTest>

#include <cmath>
#include <random>
#include <string>
#include <vector>

using namespace riasmc;

namespace {

enum Column
{
    kUpdate,
    kExcitation,
    kVariation,
    kDrift,
    kSigma,
    kRcond,
    kWarning
};

struct Fed
{
    std::vector<std::string> events;
    std::vector<double> eventTimes;
    Sample last;
};

/// A sample of an estimator with nb = na = 2.
Sample estimatorSample(long k, double ts)
{
    Sample s;
    s.k = k;
    s.t = k * ts;
    s.nb = 2;
    s.na = 2;
    s.theta[0] = 0.2;
    s.theta[1] = 0.1;
    s.theta[2] = -1.5;
    s.theta[3] = 0.5;
    s.lambda = 0.0;
    s.sigmaHat = 0.01;
    s.rcond = 0.05;
    return s;
}

template <class F> Fed feed(AdaptationHealth &h, long n, F &&make)
{
    Fed f;
    for (long k = 0; k < n; ++k) {
        Sample s = make(k);
        if (const char *text = h.observe(s)) {
            f.events.emplace_back(text);
            f.eventTimes.push_back(s.t);
        }
        f.last = s;
    }
    return f;
}

int countContaining(const Fed &f, const char *what)
{
    int n = 0;
    for (const std::string &e : f.events)
        n += e.find(what) != std::string::npos;
    return n;
}

double firstTime(const Fed &f, const char *what)
{
    for (std::size_t i = 0; i < f.events.size(); ++i)
        if (f.events[i].find(what) != std::string::npos)
            return f.eventTimes[i];
    return -1.0;
}

} // namespace

class TestAdaptationHealth : public QObject
{
    Q_OBJECT
private slots:
    void smallestEigenvalueMatchesEigen()
    {
        std::mt19937 rng(3);
        std::normal_distribution<double> g(0.0, 1.0);
        for (int n = 1; n <= kMaxTheta; ++n) {
            for (int trial = 0; trial < 20; ++trial) {
                Eigen::MatrixXd x(n + 3, n);
                for (int i = 0; i < x.rows(); ++i)
                    for (int j = 0; j < n; ++j)
                        x(i, j) = g(rng) * (j + 1); // unequal scales
                if (trial % 4 == 0)
                    x.col(n - 1) = x.col(0) * 2.0; // singular
                const Eigen::MatrixXd m = x.transpose() * x;
                double a[kMaxTheta][kMaxTheta] = {};
                for (int i = 0; i < n; ++i)
                    for (int j = i; j < n; ++j)
                        a[i][j] = m(i, j);
                const double expected =
                    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m).eigenvalues().minCoeff();
                const double got = smallestEigenvalue(a, n);
                QVERIFY2(std::abs(got - expected) <= 1e-9 * m.trace(),
                         qPrintable(QString("n=%1: %2 against Eigen's %3")
                                        .arg(n)
                                        .arg(got, 0, 'g', 12)
                                        .arg(expected, 0, 'g', 12)));
            }
        }
    }

    void columnsNamedAndAppended()
    {
        AdaptationHealth h;
        QCOMPARE(h.columnCount(), 7);
        QCOMPARE(QString(h.columnName(0)), QString("health_update"));
        QCOMPARE(QString(h.columnName(2)), QString("health_variation"));
        QCOMPARE(QString(h.columnName(6)), QString("health_warning"));
        Sample s = estimatorSample(0, 0.005);
        s.nExtra = 2; // the plant's own columns come first
        s.extra[0] = 7.0;
        h.observe(s);
        QCOMPARE(s.nExtra, 9);
        QCOMPARE(s.extra[0], 7.0);
        QVERIFY(std::isnan(s.extra[2 + kExcitation])); // no window yet
        QCOMPARE(s.extra[2 + kWarning], 0.0);
    }

    void constantRegressorIsStarved()
    {
        // phi constant: the window's matrix has rank 1, its normalised lambda_min is 0.
        HealthSettings st; // 2 s window, 8 s starving
        AdaptationHealth h(st);
        const Fed f = feed(h, 4000, [&](long k) {
            Sample s = estimatorSample(k, st.samplePeriod);
            s.y = 0.005;
            s.u = 0.2;
            return s;
        });
        QVERIFY(f.last.extra[kExcitation] < 1e-12);
        QCOMPARE(f.last.extra[kVariation], 0.0);
        QCOMPARE(f.last.extra[kUpdate], 0.0);
        QCOMPARE(f.last.extra[kWarning], double(kHealthStarved));
        QCOMPARE(countContaining(f, "starved: no excitation for 8 s"), 1);
        QCOMPARE(countContaining(f, "theta-hat frozen"), 1);
        // Judged from the first full window (2.1 s: the window and the block before it), so
        // the 8 s of no excitation are counted from t = 0.1 s.
        const double raised = firstTime(f, "starved");
        QVERIFY2(raised >= 8.0 && raised <= 8.2, qPrintable(QString::number(raised)));
        const HealthSummary sum = h.summary();
        QCOMPARE(sum.warnings[0], 1L);
        QCOMPARE(sum.firstWarning[0], raised);
        QCOMPARE(sum.warnings[1], 0L);
        QCOMPARE(sum.warnings[2], 0L);
    }

    void excitationReturnsClearsStarving()
    {
        HealthSettings st;
        AdaptationHealth h(st);
        std::mt19937 rng(5);
        std::normal_distribution<double> g(0.0, 1.0);
        const Fed f = feed(h, 4000, [&](long k) {
            Sample s = estimatorSample(k, st.samplePeriod);
            const bool rich = k >= 2000; // from t = 10 s: independent random inputs
            s.y = rich ? 0.005 * g(rng) : 0.005;
            s.u = rich ? 0.2 * g(rng) : 0.2;
            s.lambda = rich ? 0.5 : 0.0;
            return s;
        });
        QCOMPARE(countContaining(f, "starved: no excitation"), 1);
        QCOMPARE(countContaining(f, "no longer starved"), 1);
        QVERIFY(firstTime(f, "no longer starved") > 10.0);
        QVERIFY(firstTime(f, "no longer starved") < 12.5);
        // White, independent components: the normalised matrix is near the identity.
        QVERIFY2(f.last.extra[kExcitation] > 0.7, qPrintable(QString::number(f.last.extra[1])));
        QVERIFY(f.last.extra[kVariation] > 0.9); // zero-mean components: all variation
        QCOMPARE(f.last.extra[kUpdate], 1.0);    // lambda > 0 in the whole last window
        QCOMPARE(f.last.extra[kWarning], 0.0);
    }

    void updateShareIsTheWindowsShare()
    {
        AdaptationHealth h;
        std::mt19937 rng(1);
        std::normal_distribution<double> g(0.0, 1.0);
        const Fed f = feed(h, 1000, [&](long k) {
            Sample s = estimatorSample(k, 0.005);
            s.y = g(rng);
            s.u = g(rng);
            s.lambda = k % 4 == 0 ? 0.3 : 0.0;
            return s;
        });
        QCOMPARE(f.last.extra[kUpdate], 0.25);
    }

    void driftAndSigmaGrowthRates()
    {
        // theta_1 grows 0.3 per s, sigma 2e-3 per s: the rates are those; the drift beyond a
        // limit of 0.05 /s raises drifting (sigma's 4e-3 RMS of y per window does not).
        HealthSettings st;
        st.maxDrift = 0.05;
        AdaptationHealth h(st);
        std::mt19937 rng(2);
        std::normal_distribution<double> g(0.0, 1.0);
        const Fed f = feed(h, 1200, [&](long k) {
            Sample s = estimatorSample(k, st.samplePeriod);
            s.y = g(rng);
            s.u = g(rng);
            s.theta[0] = 0.2 + 0.3 * s.t;
            s.sigmaHat = 0.01 + 2e-3 * s.t;
            return s;
        });
        const Sample &s = f.last;
        double n2 = 0.0;
        for (int i = 0; i < 4; ++i)
            n2 += s.theta[i] * s.theta[i];
        const double expectedDrift = 0.3 / std::sqrt(n2);
        QVERIFY2(std::abs(s.extra[kDrift] - expectedDrift) < 1e-3 * expectedDrift,
                 qPrintable(QString("%1 against %2").arg(s.extra[kDrift]).arg(expectedDrift)));
        QVERIFY(std::abs(s.extra[kSigma] - 2e-3) < 1e-9);
        QCOMPARE(s.extra[kWarning], double(kHealthDrifting));
        QCOMPARE(countContaining(f, "drifting: theta-hat moves"), 1);
    }

    void sigmaGrowthAgainstTheOutputIsDrifting()
    {
        // sigma grows 0.5 per s with y of RMS 1: 1 x the RMS of y per 2 s window, beyond 0.5.
        HealthSettings st;
        AdaptationHealth h(st);
        std::mt19937 rng(6);
        std::normal_distribution<double> g(0.0, 1.0);
        const Fed f = feed(h, 1200, [&](long k) {
            Sample s = estimatorSample(k, st.samplePeriod);
            s.y = g(rng);
            s.u = g(rng);
            s.sigmaHat = 0.01 + 0.5 * s.t;
            return s;
        });
        QVERIFY(std::abs(f.last.extra[kSigma] - 0.5) < 1e-9);
        QCOMPARE(f.last.extra[kWarning], double(kHealthDrifting));
        QCOMPARE(countContaining(f, "sigma-hat grew"), 1);
        // Not in the first window (sigma rises from sigma(0) as the estimator starts).
        QVERIFY(firstTime(f, "drifting") > 4.0); // the second window closes at 4.095 s
    }

    void steadyThetaIsNotDrifting()
    {
        HealthSettings st;
        AdaptationHealth h(st);
        std::mt19937 rng(2);
        std::normal_distribution<double> g(0.0, 1.0);
        const Fed f = feed(h, 1200, [&](long k) {
            Sample s = estimatorSample(k, st.samplePeriod);
            s.y = g(rng);
            s.u = g(rng);
            return s;
        });
        QCOMPARE(f.last.extra[kDrift], 0.0);
        QCOMPARE(f.last.extra[kSigma], 0.0);
        QVERIFY(f.events.empty());
    }

    void placementNearSingular()
    {
        for (bool held : {false, true}) {
            AdaptationHealth h;
            std::mt19937 rng(4);
            std::normal_distribution<double> g(0.0, 1.0);
            const Fed f = feed(h, 1200, [&](long k) {
                Sample s = estimatorSample(k, 0.005);
                s.y = g(rng);
                s.u = g(rng);
                const bool bad = k >= 500 && k < 700;
                if (held)
                    s.flags = bad ? std::uint32_t(kFlagWeightsHeld) : 0u;
                else
                    s.rcond = bad ? 3e-9 : 0.05;
                return s;
            });
            QCOMPARE(countContaining(f, "placement near singular"), 1);
            QCOMPARE(countContaining(f, "placement well conditioned again"), 1);
            if (!held)
                QCOMPARE(countContaining(f, "rcond 3e-09"), 1);
            QCOMPARE(h.summary().warnings[2], 1L);
        }
    }

    void controllerWithoutEstimatorHasNanColumns()
    {
        AdaptationHealth h;
        const Fed f = feed(h, 2000, [&](long k) {
            Sample s; // the FLC's, the PID's: nb = na = 0
            s.k = k;
            s.t = k * 0.005;
            return s;
        });
        QVERIFY(f.events.empty());
        for (int i = 0; i < 6; ++i)
            QVERIFY(std::isnan(f.last.extra[i]));
    }

    void badSettingsRefused()
    {
        HealthSettings st;
        st.starveSeconds = 1.0; // shorter than the 2 s window
        QVERIFY(healthSettingsError(st) != nullptr);
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument, AdaptationHealth{st});
        st = HealthSettings{};
        st.samplePeriod = 0.0;
        QVERIFY(healthSettingsError(st) != nullptr);
        QVERIFY(healthSettingsError(HealthSettings{}) == nullptr);
    }

    /// The real loop: RIASMC on the paper's Section V plant. A constant reference starves the
    /// estimator; a square wave keeps it healthy.
    void realLoopConstantAgainstSquare()
    {
        for (bool square : {false, true}) {
            RiasmcController c; // the paper's Section V settings
            Section5Plant plant(0.0, 7);
            HealthSettings st;
            st.samplePeriod = 1.0; // the example's samples: one per unit of time
            st.windowSeconds = 40.0;
            st.starveSeconds = 100.0;
            st.maxDrift = 10.0;
            st.maxSigmaGrowth = 10.0;
            AdaptationHealth h(st);
            std::vector<std::string> events;
            Sample s;
            for (int k = 0; k < 600; ++k) {
                const double ref = square ? ((k / 25) % 2 ? 1.0 : -1.0) : 1.0;
                s = Sample{};
                s.k = k;
                s.t = k;
                s.y = plant.output();
                const double u = c.step(s.y, ref);
                c.fillSample(s);
                if (const char *text = h.observe(s))
                    events.emplace_back(text);
                plant.advance(u);
            }
            QVERIFY(std::isfinite(s.extra[kRcond]) && s.extra[kRcond] > 1e-6);
            if (square) {
                QVERIFY2(s.extra[kExcitation] > 1e-3,
                         qPrintable(QString::number(s.extra[kExcitation])));
                QVERIFY(events.empty());
            } else {
                QVERIFY2(s.extra[kExcitation] < 1e-6,
                         qPrintable(QString::number(s.extra[kExcitation])));
                QCOMPARE(s.extra[kWarning], double(kHealthStarved));
            }
        }
    }
};

QTEST_GUILESS_MAIN(TestAdaptationHealth)
#include "tst_adaptation_health.moc"
