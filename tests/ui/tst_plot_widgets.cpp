// The pieces under the dashboard: the series store, min/max decimation, the Γ pole/coefficient
// conversions of the parameter editor, the run CSV reader, and the dashboard's pause, zoom and
// cursor read-out.
#include "ui/dashboard.h"
#include "ui/min_max_decimation.h"
#include "ui/param_editor.h"
#include "ui/run_csv.h"
#include "ui/series_store.h"

#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QTemporaryDir>
#include <QValueAxis>
#include <QtTest>
#include <cmath>

using namespace riasmc;
using namespace riasmc::ui;

namespace {

/// The SMA rig's plots: y in m (shown in mm), u in A within 0 .. 0.4, at 100 Hz.
PlotSetup smaSetup()
{
    PlotSetup setup;
    setup.yUnit = QStringLiteral("m");
    setup.uUnit = QStringLiteral("A");
    setup.samplePeriod = 0.01;
    setup.uMin = 0;
    setup.uMax = 0.4;
    return setup;
}

Sample sampleAt(long k, double ts, double y)
{
    Sample s;
    s.k = k;
    s.t = k * ts;
    s.y = y;
    s.yRef = 1.0;
    s.u = 0.1;
    s.e = 0.01;
    s.sigmaHat = 0.02;
    s.zetaHat = 0.0;
    s.chi = 1;
    s.lambda = 0;
    s.s = 0;
    s.nb = 2;
    s.na = 2;
    s.theta[0] = 0.5;
    s.theta[1] = 0.25;
    s.theta[2] = -1.5;
    s.theta[3] = 0.5;
    return s;
}

} // namespace

class TstPlotWidgets : public QObject
{
    Q_OBJECT
private slots:
    void storeIsARingSearchedByTime()
    {
        SeriesStore store(100, 0); // no min/max history: the oldest are dropped
        for (long k = 0; k < 250; ++k)
            store.append(sampleAt(k, 0.01, static_cast<double>(k)));
        QCOMPARE(store.size(), std::size_t(100));
        QCOMPARE(store.appended(), std::size_t(250));
        QCOMPARE(store.time(0), 1.5); // the oldest kept: k = 150
        QCOMPARE(store.value(SeriesStore::Y, 99), 249.0f);
        QCOMPARE(store.lowerBound(2.0), std::size_t(50));
        QCOMPARE(store.nearest(2.004), std::size_t(50));
        QCOMPARE(store.value(SeriesStore::AbsE, 0), 0.01f);
    }

    void decimationKeepsEveryPeak()
    {
        // 60 s at 1 kHz of a sine with one single-sample spike: 500 buckets keep the spike.
        SeriesStore store(60001);
        for (long k = 0; k <= 60000; ++k)
            store.append(sampleAt(k, 0.001, std::sin(k * 0.001) + (k == 31234 ? 5.0 : 0.0)));
        std::vector<std::size_t> edges;
        bucketEdges(store, 0.0, 60.0, 500, edges);
        QVERIFY(edges.size() <= 501);
        QList<QPointF> points;
        double lo = 1e300, hi = -1e300;
        decimateMinMax(store, SeriesStore::Y, edges, 1.0, points, lo, hi);
        QVERIFY(points.size() <= 1000);
        QVERIFY(points.size() >= 500);
        QVERIFY(std::abs(hi - (std::sin(31.234) + 5.0)) < 1e-5);
        QVERIFY(lo < -0.999);
        for (int i = 1; i < points.size(); ++i)
            QVERIFY(points[i].x() >= points[i - 1].x()); // in time order
    }

    void gammaPolesAndCoefficients()
    {
        std::vector<std::complex<double>> poles;
        QString why;
        QVERIFY(parseComplexList(QStringLiteral("0.4, 0.4"), poles, &why));
        Poly g;
        QVERIFY(polyFromPoles(poles, g, &why));
        QCOMPARE(formatList(g), QStringLiteral("1, -0.8, 0.16"));
        QVERIFY(parseComplexList(QStringLiteral("0.3+0.2i, 0.3-0.2i"), poles, &why));
        QVERIFY(polyFromPoles(poles, g, &why));
        QCOMPARE(formatList(g), QStringLiteral("1, -0.6, 0.13"));
        QVERIFY(parseComplexList(QStringLiteral("0.3+0.2i"), poles, &why));
        QVERIFY(!polyFromPoles(poles, g, &why));
        QVERIFY(why.contains(QLatin1String("conjugate")));
        QVERIFY(!parseComplexList(QStringLiteral("0.4, abc"), poles, &why));
        QVERIFY(why.contains(QLatin1String("abc")));
    }

    void editorKeepsPolesAndCoefficientsInSync()
    {
        ParamEditor editor;
        editor.show();
        auto *coefficients = editor.findChild<QLineEdit *>(QStringLiteral("gammaCoefficients"));
        auto *poles = editor.findChild<QLineEdit *>(QStringLiteral("gammaPoles"));
        QCOMPARE(poles->text(), QStringLiteral("0.4, 0.4"));
        coefficients->selectAll();
        QTest::keyClick(coefficients, Qt::Key_Backspace);
        QTest::keyClicks(coefficients, QStringLiteral("1, -0.5"));
        QCOMPARE(poles->text(), QStringLiteral("0.5"));
        QVERIFY(editor.canApply());
        QSignalSpy applied(&editor, &ParamEditor::applyRequested);
        QTest::mouseClick(editor.findChild<QPushButton *>(QStringLiteral("applyParams")),
                          Qt::LeftButton);
        QCOMPARE(applied.count(), 1);
        editor.markApplied(*editor.edited());
        QVERIFY(!editor.canApply());
        auto *chi = editor.findChild<QLineEdit *>(QStringLiteral("chiBar"));
        chi->selectAll();
        QTest::keyClick(chi, Qt::Key_Backspace);
        QTest::keyClicks(chi, QStringLiteral("0.9"));
        QVERIFY(!editor.canApply());
        QVERIFY(editor.reason().contains(QLatin1String("chi_bar = 0.9 is invalid")));
        chi->selectAll();
        QTest::keyClicks(chi, QStringLiteral("x"));
        QVERIFY(editor.reason().contains(QLatin1String("not a number")));
    }

    void runCsvReadsBack()
    {
        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("run.csv"));
        QFile f(path);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write("# riasmc-tuner test\nk,t,y_ref,y,u,e,lambda,sigma_hat,zeta_hat,chi,s,b1,a1,"
                "p0,q0,R,flags\n0,0,1,0,0.5,nan,nan,0,0,0,0,0.1,-0.9,1,0.1,1,\n"
                "1,0.5,1,0.25,0.5,-0.2,0,0,0,1,0,0.1,-0.9,1,0.1,1,clamped\n1,1,1");
        f.close();
        QString error;
        std::unique_ptr<SeriesStore> store = loadRunCsv(path, &error);
        QVERIFY2(store, qPrintable(error));
        QCOMPARE(store->size(), std::size_t(2)); // the incomplete last line is dropped
        QCOMPARE(store->nb(), 1);
        QCOMPARE(store->na(), 1);
        QCOMPARE(store->value(SeriesStore::Y, 1), 0.25f);
        QCOMPARE(store->value(SeriesStore::AbsE, 1), 0.2f);
        QCOMPARE(store->value(SeriesStore::Theta + 1, 0), -0.9f);
        QVERIFY(!loadRunCsv(dir.filePath(QStringLiteral("none.csv")), &error));
    }

    void pauseZoomAndCursor()
    {
        Dashboard d;
        d.configure(smaSetup());
        d.resize(1000, 700);
        d.show();
        for (long k = 0; k < 3000; ++k)
            d.append(sampleAt(k, 0.01, 0.002));
        d.setWindow(Dashboard::Window::Seconds10);
        d.replot();
        // The live window ends at the newest sample, moved in steps of a few pixels.
        QVERIFY2(d.rangeEnd() >= 29.99 && d.rangeEnd() < 29.99 + 0.2,
                 qPrintable(QString::number(d.rangeEnd())));
        QVERIFY(std::abs(d.rangeEnd() - d.rangeStart() - 10.0) < 1e-9);
        QVERIFY(d.plots().first()->valueAxis()->titleText().contains(QLatin1String("[mm]")));
        d.setPaused(true);
        d.setRange(5.0, 6.0); // a zoom while paused
        for (long k = 3000; k < 3100; ++k)
            d.append(sampleAt(k, 0.01, 0.003)); // recording goes on
        d.replot();
        QCOMPARE(d.rangeStart(), 5.0);
        QCOMPARE(d.plots().first()->timeAxis()->min(), 5.0);
        d.setCursorTime(5.5);
        QVERIFY2(d.cursorText().contains(QLatin1String("t = 5.5 s")), qPrintable(d.cursorText()));
        QVERIFY(d.cursorText().contains(QLatin1String("y 2 mm")));
        QVERIFY2(d.cursorText().contains(QStringLiteral("â2 0.5")), qPrintable(d.cursorText()));
        d.setPaused(false);
        d.replot();
        QVERIFY(d.rangeEnd() >= 30.99 && d.rangeEnd() < 30.99 + 0.2);
        d.addMarker(30.0, QStringLiteral("ε applied"), Qt::darkGreen);
        QCOMPARE(d.markerCount(), 1);
        QTemporaryDir dir;
        QString error;
        QVERIFY(d.savePng(dir.filePath(QStringLiteral("plots.png")), {}, &error));
        QVERIFY(QImage(dir.filePath(QStringLiteral("plots.png"))).width() > 500);
    }

    // The time ticks settle at every plot width: the labels of one step moved the plot
    // area by a pixel, the step chosen from that width flipped back (0.5 s <-> 1 s over 5.1 s
    // near 330 px), and the layout never ended (the GUI froze in Qt Charts' axis layout).
    void timeTicksSettleAtEveryWidth()
    {
        SeriesStore store(2000);
        for (long k = 0; k <= 1020; ++k)
            store.append(sampleAt(k, 0.005, 0.002));
        PlotView view(QStringLiteral("y"), QStringLiteral("y [mm]"));
        view.addTrace(&store, SeriesStore::Y, QStringLiteral("y"), Qt::blue);
        view.show();
        QVERIFY(QTest::qWaitForWindowExposed(&view));
        QStringList unsettled;
        for (int width = 300; width <= 480; ++width) {
            view.resize(width, 240);
            view.refresh(0.0, 5.1, true);
            int changes = 0;
            const QMetaObject::Connection c = connect(
                view.timeAxis(), &QValueAxis::tickIntervalChanged, this, [&changes] { ++changes; });
            for (int round = 0; round < 20; ++round)
                QCoreApplication::processEvents();
            changes = 0; // what the resize caused is done; now nothing may change
            for (int round = 0; round < 20; ++round)
                QCoreApplication::processEvents();
            disconnect(c);
            if (changes > 0)
                unsettled << QStringLiteral("%1 px: %2 changes").arg(width).arg(changes);
        }
        QVERIFY2(unsettled.isEmpty(), qPrintable(unsettled.join(QStringLiteral(", "))));
    }

    // The read-out above the plots shows every line at every width: at 1600x1000 with the
    // Tuning tab (the plots about 600 px wide) its text took three lines and the third was
    // cut off.
    void readoutNeverCutOff()
    {
        Dashboard d;
        d.configure(smaSetup());
        d.show();
        for (long k = 0; k < 200; ++k) {
            Sample s = sampleAt(k, 0.01, -0.0012345);
            s.sigmaHat = -1.2345e-7; // long numbers everywhere
            s.zetaHat = -1.2345e-7;
            s.s = -1.2345e-7;
            d.append(s);
        }
        d.replot();
        auto *readout = d.findChild<QLabel *>(QStringLiteral("cursorReadout"));
        QVERIFY(readout);
        const int lineHeight = QFontMetrics(readout->font()).lineSpacing();
        int heights = 0, last = 0;
        for (int w : {1400, 900, 640, 600, 520, 400, 300}) {
            d.resize(w, 700);
            QTest::qWait(20); // the layout and the resize event
            const int need = readout->heightForWidth(readout->contentsRect().width());
            QVERIFY2(readout->height() >= need,
                     qPrintable(QStringLiteral("at %1 px: %2 px for text that needs %3 px")
                                    .arg(w)
                                    .arg(readout->height())
                                    .arg(need)));
            QVERIFY(readout->height() >= 2 * lineHeight);
            heights += readout->height() != last ? 1 : 0;
            last = readout->height();
        }
        QVERIFY2(heights >= 3, "narrower plots get more lines");
        // The height follows the width, not the values: new samples do not move the plots.
        const int before = readout->height();
        for (long k = 200; k < 300; ++k)
            d.append(sampleAt(k, 0.01, 0.001));
        d.replot();
        QCOMPARE(readout->height(), before);
    }
};

QTEST_MAIN(TstPlotWidgets)
#include "tst_plot_widgets.moc"
