// The RIASMC controller in closed loop with the paper's Section V plant, and the algebra
// of its control law.
#include "core/csv_format.h"
#include "core/diophantine.h"
#include "core/metrics.h"
#include "core/riasmc_controller.h"
#include "core/run_loop.h"
#include "core/section5_plant.h"

#include <QtTest>
#include <vector>

#include "../common/csv_reader.h"

using namespace riasmc;

namespace {

class VectorSink : public SampleSink
{
public:
    std::vector<Sample> samples;
    void consume(const Sample &s) override { samples.push_back(s); }
};

std::vector<Sample> runSection5(double noise, std::uint64_t seed, RiasmcParams params = {},
                                long steps = 200)
{
    RiasmcController controller(params);
    Section5Plant plant(noise, seed);
    PlantIo io(plant);
    const Reference ref = Reference::paperSquare();
    VectorSink sink;
    ControlLoop loop(controller, io, ref, sink);
    LoopOptions options;
    options.steps = steps + 1;
    loop.run(options);
    return sink.samples;
}

double rmseFrom(const std::vector<Sample> &samples, long kStart)
{
    MetricsAccumulator m(1.0, double(kStart));
    for (const Sample &s : samples)
        m.add(s);
    return m.result().rmse;
}

/// ||H||_2 of H(z^-1) = num(z^-1) / den(z^-1) from its impulse response.
double h2Norm(const Poly &num, const Poly &den)
{
    std::vector<double> h(2000, 0.0);
    double sum = 0.0;
    for (int k = 0; k < int(h.size()); ++k) {
        double v = num[k];
        for (int i = 1; i < den.size(); ++i)
            if (k - i >= 0)
                v -= den[i] * h[k - i];
        h[k] = v / den[0];
        sum += h[k] * h[k];
    }
    return std::sqrt(sum);
}

} // namespace

class TestRiasmcController : public QObject
{
    Q_OBJECT
private slots:
    void sectionVRunMatchesTheReferenceRun()
    {
        // Conformance: 1000 steps of the Section V run (noise, adaptation, held dead zone)
        // against a reference recorded with the former SVD-based Diophantine solve. Every
        // recorded value must agree to 1e-12 (relative above 1), the flags exactly.
        const test::CsvTable ref = test::readCsvFile(
            QStringLiteral(RIASMC_SOURCE_DIR "/tests/core/data/section5_reference.csv"));
        QVERIFY2(ref.error.isEmpty(), qPrintable(ref.error));
        QCOMPARE(ref.rows.size(), 1001);
        RiasmcParams p;
        p.epsilon = 1.5;
        p.chiBar = 1.05;
        p.gamma = Poly{1.0, -0.8, 0.16};
        p.theta0 = Poly{0.2, 0.2, -1.5, 0.5};
        p.sigma0 = 0.0;
        p.r0 = 1.0;
        const auto samples = runSection5(0.05, 1, p, 1000);
        QCOMPARE(int(samples.size()), 1001);
        double worst = 0.0;
        for (int k = 0; k < 1001; ++k) {
            const Sample &s = samples[k];
            const std::vector<std::pair<QString, double>> values{{"y_ref", s.yRef},
                                                                 {"y", s.y},
                                                                 {"u", s.u},
                                                                 {"e", s.e},
                                                                 {"lambda", s.lambda},
                                                                 {"sigma_hat", s.sigmaHat},
                                                                 {"zeta_hat", s.zetaHat},
                                                                 {"chi", s.chi},
                                                                 {"s", s.s},
                                                                 {"b1", s.theta[0]},
                                                                 {"b2", s.theta[1]},
                                                                 {"a1", s.theta[2]},
                                                                 {"a2", s.theta[3]},
                                                                 {"p0", s.p[0]},
                                                                 {"p1", s.p[1]},
                                                                 {"p2", s.p[2]},
                                                                 {"q0", s.q[0]},
                                                                 {"q1", s.q[1]},
                                                                 {"R", s.R}};
            for (const auto &[name, v] : values) {
                bool ok = false;
                const double r = ref.number(k, name, &ok);
                QVERIFY2(ok, qPrintable(QString("k=%1 %2 unreadable").arg(k).arg(name)));
                const double d = std::abs(v - r) / std::max(1.0, std::abs(r));
                worst = std::max(worst, d);
                QVERIFY2(d <= 1e-12, qPrintable(QString("k=%1 %2: %3 vs reference %4")
                                                    .arg(k)
                                                    .arg(name)
                                                    .arg(v, 0, 'g', 17)
                                                    .arg(r, 0, 'g', 17)));
            }
            QCOMPARE(QString::fromStdString(flagsText(s.flags)),
                     ref.rows[k][ref.column(QStringLiteral("flags"))]);
        }
        qInfo("largest deviation from the reference run: %.3g", worst);
    }

    void noiseFreeErrorVanishesInEveryHalfPeriod()
    {
        // With w = 0 (only the bounded nonlinear zeta remains) the loop must settle to zero
        // tracking error within each half period of 50 samples.
        const auto samples = runSection5(0.0, 1);
        QCOMPARE(int(samples.size()), 201);
        for (int start : {0, 50, 100, 150}) {
            double worstTail = 0.0;
            for (int k = start + 40; k <= start + 50 && k <= 200; ++k)
                worstTail = std::max(worstTail, std::abs(samples[k].y - samples[k].yRef));
            QVERIFY2(worstTail < 1e-4,
                     qPrintable(QString("half period from %1: |y - y*| = %2 in its last 10 samples")
                                    .arg(start)
                                    .arg(worstTail)));
        }
        for (const Sample &s : samples)
            QVERIFY(std::isfinite(s.y) && std::isfinite(s.u));
    }

    void noisyRunsStayBoundedOverSeeds()
    {
        // Noise 0.05 over 20 seeds: every signal bounded, and the RMSE after the first 10
        // steps below a bound built from two parts:
        //  - the deterministic part: the same run without noise (the step transients at
        //    k = 50, 100, 150 with the non-minimum-phase zero), rmseClean;
        //  - the noise part: with the true model, eq. 34 gives Gamma y = T e + ..., so white
        //    model error of std sigma_w reaches y through T/Gamma, T = p0 B + Q, with RMS
        //    ||T/Gamma||_2 sigma_w. The estimates are not the true ones (the dead zone stops
        //    adaptation, theta_hat wanders with the noise) and the noise also perturbs the
        //    transients, so the noise part is allowed three times that, and the two parts add
        //    in quadrature (uncorrelated).
        const double sigmaW = 0.05;
        const double rmseClean = rmseFrom(runSection5(0.0, 1), 10);
        const DiophantineSolution truth =
            solveDiophantine(Poly{1.0, -2.0, 0.8}, Poly{0.25, 0.3}, Poly{1.0, -0.8, 0.16});
        QVERIFY(truth.ok);
        const Poly t = Poly{0.25, 0.3}.scaled(truth.p[0]) + truth.q;
        const double gain = h2Norm(t, Poly{1.0, -0.8, 0.16});
        const double bound = std::sqrt(rmseClean * rmseClean + std::pow(3.0 * gain * sigmaW, 2));
        double worst = 0.0;
        for (std::uint64_t seed = 1; seed <= 20; ++seed) {
            const auto samples = runSection5(sigmaW, seed);
            for (const Sample &s : samples) {
                QVERIFY(std::abs(s.y) < 5.0);
                QVERIFY(std::abs(s.u) < 10.0);
                QVERIFY(std::isfinite(s.sigmaHat) && s.sigmaHat < 2.0);
                for (int i = 0; i < 4; ++i)
                    QVERIFY(std::abs(s.theta[i]) < 10.0);
            }
            worst = std::max(worst, rmseFrom(samples, 10));
        }
        qInfo(
            "RMSE (k >= 10): clean %.4f, ||T/Gamma||_2 = %.3f, bound %.4f, worst of 20 seeds %.4f",
            rmseClean, gain, bound, worst);
        QVERIFY2(worst < bound,
                 qPrintable(QString("worst RMSE %1 >= bound %2").arg(worst).arg(bound)));
    }

    void controlLawSatisfiesSlidingIdentity()
    {
        // Eq. 31: p0(k) e(k+1) = s(k+1) + p0(k) chi(k) zeta(k), where s(k+1) uses the weights
        // of step k. It holds whenever u(k) came from eq. 20 (not clamped, not held), for
        // any data: this checks steps 10-11 and eq. 19 against each other.
        const auto samples = runSection5(0.05, 3);
        int checked = 0;
        for (size_t k = 0; k + 1 < samples.size(); ++k) {
            const Sample &now = samples[k], &next = samples[k + 1];
            if (now.flags & (kFlagClamped | kFlagInputHeld | kFlagWeightsHeld))
                continue;
            const double lhs = now.p[0] * next.e;
            const double rhs = next.s + now.p[0] * now.chi * now.zetaHat;
            QVERIFY2(std::abs(lhs - rhs) < 1e-9 * (1.0 + std::abs(lhs)),
                     qPrintable(QString("k=%1: %2 vs %3").arg(k).arg(lhs).arg(rhs)));
            ++checked;
        }
        QVERIFY(checked > 150);
    }

    void weightsSatisfyDiophantineEveryStep()
    {
        const auto samples = runSection5(0.05, 4);
        for (const Sample &s : samples) {
            const Poly b{s.theta[0], s.theta[1]};
            const Poly a{1.0, s.theta[2], s.theta[3]};
            const Poly p = Poly::fromArray(s.p, s.np), q = Poly::fromArray(s.q, s.nq);
            QVERIFY(Poly::maxAbsDifference(p * b + q * a, Poly{1.0, -0.8, 0.16}) < 1e-10);
            QVERIFY(std::abs(s.R - p.valueAtOne()) < 1e-12);
        }
    }

    void inputLimitsAreApplied()
    {
        RiasmcParams p;
        p.uMin = -0.5;
        p.uMax = 0.5;
        const auto samples = runSection5(0.0, 1, p);
        bool clamped = false;
        for (const Sample &s : samples) {
            QVERIFY(s.u >= -0.5 && s.u <= 0.5);
            clamped = clamped || (s.flags & kFlagClamped);
        }
        QVERIFY(clamped);
        // The applied (clamped) input is the one in the regressor of the next step.
        RiasmcController c(p);
        c.step(0.0, 10.0); // asks for far more than 0.5
        QCOMPARE(c.state().uHist[0], 0.5);
    }

    void fixedWeightsAreUsedAsGiven()
    {
        RiasmcParams p;
        p.fixedWeights = true;
        p.pFixed = Poly{1.035, -0.5125, -0.5144};
        p.qFixed = Poly{0.01};
        RiasmcController c(p);
        QCOMPARE(QString(c.typeName()), QString("riasmc-fixed"));
        for (int k = 0; k < 20; ++k)
            c.step(0.1 * k, 1.0);
        Sample s;
        c.fillSample(s);
        QCOMPARE(s.p[0], 1.035);
        QCOMPARE(s.p[2], -0.5144);
        QCOMPARE(s.q[0], 0.01);
        QCOMPARE(s.q[1], -0.01);
        QVERIFY(std::abs(s.R - (1.035 - 0.5125 - 0.5144)) < 1e-15);
        QVERIFY(!(s.flags & kFlagWeightsHeld));
    }

    void resetRestoresInitialState()
    {
        RiasmcController c;
        for (int k = 0; k < 30; ++k)
            c.step(std::sin(0.3 * k), 1.0);
        c.reset();
        QCOMPARE(c.state().k, 0L);
        QCOMPARE(c.state().theta[2], -1.5);
        QCOMPARE(c.state().sigmaHat, 0.0);
        QCOMPARE(c.state().r, 1.0);
        const auto a = runSection5(0.05, 9);
        // The same run twice from reset gives the same numbers (deterministic, seeded).
        const auto b = runSection5(0.05, 9);
        for (size_t k = 0; k < a.size(); ++k)
            QCOMPARE(a[k].u, b[k].u);
    }

    void firstStepByHand()
    {
        // k = 0: phi = 0, so e = y, r = r0, lambda = 1 (sigma0 = 0), theta unchanged,
        // zeta = y; chi = 0 (|e| > 0). u(0) = (R y*(1) - sum s_j y(1-j)) / t1.
        RiasmcController c;
        const double y0 = 0.3;
        const double u = c.step(y0, 1.0);
        const RiasmcState &st = c.state();
        QCOMPARE(st.e, y0);
        QCOMPARE(st.chi, 0.0);
        const double p0 = st.p[0];
        const double s1 = st.p[1] - p0 * -1.5;
        const double expected = (st.R * 1.0 - s1 * y0) / (p0 * 0.2 + st.q[0]);
        QVERIFY(std::abs(u - expected) < 1e-12);
    }
};

QTEST_GUILESS_MAIN(TestRiasmcController)
#include "tst_riasmc_controller.moc"
