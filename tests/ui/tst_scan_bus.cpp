// The Device tab's Scan bus, driven as a user would (real clicks and keys through the
// window system path, offscreen): EtherCAT chosen, the segment's UDP port typed into the
// form, Scan bus clicked; the report shows the simulated terminals as a slave-info tool
// would (identity, states, SMs, FMMUs, the PDO assignment read over CoE, ports, DC), the
// segment is back in INIT, and while a device is connected the button is disabled.
#include "devices/ethercat/sim/segment_server.h"
#include "tests/common/gui_fixture.h"
#include "tests/ethercat/ethercat_test_rig.h"
#include "ui/device_panel.h"
#include "ui/main_window.h"

#include <QAbstractSpinBox>
#include <QComboBox>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QTemporaryDir>
#include <QtTest>

using namespace riasmc;
using riasmc::test::child;
using riasmc::test::clickAt;
using riasmc::test::reveal;
using riasmc::ui::MainWindow;

class TstScanBus : public QObject
{
    Q_OBJECT
    QTemporaryDir m_runs;

private slots:
    void initTestCase()
    {
        test::initTestApp("tst_scan_bus", FAKE_PLUGIN_DIR);
        QVERIFY(m_runs.isValid());
    }

    void scanBusShowsTheSegment()
    {
        ec::sim::SegmentConfig cfg;
        cfg.el3102Pdo = ec::sim::El3102Pdo::Standard;
        ec::test::UdpSegmentRig rig(cfg);
        auto w = test::makeMainWindow(m_runs.path());
        auto *backend = child<QComboBox>(w.get(), "deviceBackend");
        auto *scan = child<QPushButton>(w.get(), "deviceScanBus");
        reveal(*w, backend);
        QVERIFY(!scan->isVisible()); // the simulated plant has no bus
        QVERIFY(test::pickItem(backend, QStringLiteral("ethercat")));
        QCoreApplication::processEvents();
        QVERIFY(scan->isVisible() && scan->isEnabled());
        // The segment's port, typed.
        auto *port = child<QAbstractSpinBox>(w.get(), "device_port");
        reveal(*w, port);
        clickAt(port);
        QWidget *focus = QApplication::focusWidget();
        QVERIFY(focus);
        QTest::keyClick(focus, Qt::Key_A, Qt::ControlModifier);
        QTest::keyClicks(focus, QString::number(rig.port()));
        QTest::keyClick(focus, Qt::Key_Tab);
        reveal(*w, scan);
        clickAt(scan);
        QVERIFY(!scan->isEnabled()); // scanning
        auto *report = child<QPlainTextEdit>(w.get(), "deviceScanReport");
        QTRY_VERIFY_WITH_TIMEOUT(scan->isEnabled(), 15000);
        const QString text = report->toPlainText();
        for (const char *part :
             {"3 slaves", "Slave 1: EK1100", "Slave 2: EL4102", "Slave 3: EL3102",
              "product 0x0C1E3052", "state as found INIT", "firmware \"03\"", "SM2 0x1100 4 bytes",
              "FMMU0 logical 0x00000004, 8 bytes -> 0x1180, read (inputs)",
              "inputs (8 bytes, from CoE 0x1C12/0x1C13)", "TxPDO 0x1A02",
              "0x6000:11 16 bit at byte 2.0", "RxPDO 0x1600", "0x3001:01 16 bit at byte 0.0",
              "DC yes", "ports 0 open, 1 closed, 2 closed, 3 closed",
              "expected WKC of the cyclic LRW 3"})
            QVERIFY2(text.contains(QLatin1String(part)),
                     qPrintable(part + QStringLiteral("\n") + text));
        for (int p = 1; p <= 3; ++p)
            QCOMPARE(rig.segment().alStatus(p), std::uint8_t(ec::kStateInit));
        // Connected: the bus belongs to the device; no scan.
        auto *connectButton = child<QPushButton>(w.get(), "deviceConnect");
        reveal(*w, connectButton);
        clickAt(connectButton);
        QTRY_COMPARE_WITH_TIMEOUT(w->state(), MainWindow::RunState::Connected, 15000);
        QVERIFY(!scan->isEnabled());
    }
};

QTEST_MAIN(TstScanBus)
#include "tst_scan_bus.moc"
