// Polynomials in z^-1: product, value at 1, roots and the stability test.
#include "core/poly.h"

#include <QtTest>
#include <algorithm>

using riasmc::Poly;
using riasmc::polynomialRoots;

class TestPoly : public QObject
{
    Q_OBJECT
private slots:
    void productMatchesHandExpansion()
    {
        // (1 - 0.4 z^-1)^2 = 1 - 0.8 z^-1 + 0.16 z^-2
        const Poly g = Poly{1.0, -0.4} * Poly{1.0, -0.4};
        QCOMPARE(g.size(), 3);
        QVERIFY(std::abs(g[0] - 1.0) < 1e-15);
        QVERIFY(std::abs(g[1] + 0.8) < 1e-15);
        QVERIFY(std::abs(g[2] - 0.16) < 1e-15);
        QCOMPARE(g[7], 0.0); // outside the support
    }
    void valueAtOne()
    {
        QCOMPARE((Poly{1.035, -0.5125, -0.5144}).valueAtOne(), 1.035 - 0.5125 - 0.5144);
        QCOMPARE((Poly{1.0, -2.0, 0.8} * Poly{1.0, -1.0}).valueAtOne(), 0.0);
    }
    void rootsOfKnownPolynomials()
    {
        // A = 1 - 2 z^-1 + 0.8 z^-2: z^2 - 2 z + 0.8 = 0, z = 1 +- sqrt(0.2).
        auto roots = Poly{1.0, -2.0, 0.8}.roots();
        QCOMPARE(int(roots.size()), 2);
        std::sort(roots.begin(), roots.end(), [](auto a, auto b) { return a.real() < b.real(); });
        QVERIFY(std::abs(roots[0] - std::complex<double>(1.0 - std::sqrt(0.2), 0)) < 1e-12);
        QVERIFY(std::abs(roots[1] - std::complex<double>(1.0 + std::sqrt(0.2), 0)) < 1e-12);
        // B = 0.25 + 0.3 z^-1: zero at -1.2 (non-minimum phase).
        roots = Poly{0.25, 0.3}.roots();
        QVERIFY(std::abs(roots[0] - std::complex<double>(-1.2, 0)) < 1e-12);
        // Complex pair: 1 - z^-1 + 0.5 z^-2, z = 0.5 +- 0.5i.
        roots = Poly{1.0, -1.0, 0.5}.roots();
        QVERIFY(std::abs(std::abs(roots[0]) - std::sqrt(0.5)) < 1e-12);
    }
    // The one root finder (Poly::roots and identification's poles and zeros): any degree,
    // leading zeros dropped.
    void polynomialRootsAnyDegree()
    {
        auto roots = polynomialRoots({0.0, 0.0, 1.0, -2.0, 0.8}); // = z^2 - 2 z + 0.8
        QCOMPARE(int(roots.size()), 2);
        for (const auto &z : roots)
            QVERIFY(std::abs(z * z - 2.0 * z + 0.8) < 1e-12);
        std::vector<double> c(31, 0.0); // z^30 - 0.5: beyond Poly::kCapacity
        c.front() = 1.0;
        c.back() = -0.5;
        roots = polynomialRoots(c);
        QCOMPARE(int(roots.size()), 30);
        for (const auto &z : roots)
            QVERIFY(std::abs(std::abs(z) - std::pow(0.5, 1.0 / 30.0)) < 1e-9);
        QVERIFY(polynomialRoots({0.0, 3.0}).empty()); // a constant has none
        QVERIFY(polynomialRoots({}).empty());
    }
    void stability()
    {
        double worst = 0;
        QVERIFY(Poly({1.0, -0.8, 0.16}).isStable(&worst));
        QVERIFY(std::abs(worst - 0.4) < 1e-6);
        QVERIFY(Poly({1.0, -0.97}).isStable());
        QVERIFY(!Poly({1.0, -2.0, 0.8}).isStable(&worst));
        QVERIFY(worst > 1.4);
        QVERIFY(!Poly({1.0, -1.0}).isStable()); // root on the unit circle
        QVERIFY(Poly({1.0}).isStable());        // no roots
        QVERIFY(!Poly({0.0, 1.0}).isStable());  // leading zero: degree drops, refused
        QVERIFY(!Poly({1.0, NAN}).isStable());
    }
};

QTEST_GUILESS_MAIN(TestPoly)
#include "tst_poly.moc"
