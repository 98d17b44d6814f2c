// The GUI without friction (the Tuning tab's part is in tst_tuning_panel.cpp): the main
// window driven as a user would (offscreen), real widgets, real keys, clicks and wheel
// notches, a real run of the simulated rig and of the fake device.
#include "app/run_config.h"
#include "app/run_session.h"
#include "tests/common/csv_reader.h"
#include "tests/common/gui_fixture.h"
#include "ui/dashboard.h"
#include "ui/device_panel.h"
#include "ui/main_window.h"
#include "ui/param_editor.h"
#include "ui/plot_view.h"

#include <QAbstractSpinBox>
#include <QApplication>
#include <QChart>
#include <QComboBox>
#include <QDir>
#include <QFileDialog>
#include <QImage>
#include <QImageReader>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QMessageBox>
#include <QPushButton>
#include <QScrollArea>
#include <QScrollBar>
#include <QStyle>
#include <QStyleOptionComboBox>
#include <QTabBar>
#include <QTabWidget>
#include <QTemporaryDir>
#include <QValueAxis>
#include <QtTest>
#include <cmath>

using namespace riasmc;
using riasmc::test::child;
using riasmc::test::clickAt;
using riasmc::test::shownWindow;
using riasmc::ui::MainWindow;

class TstGuiFriction : public QObject
{
    Q_OBJECT

    QTemporaryDir m_runs;
    QTemporaryDir m_data; ///< XDG_DATA_HOME: the user presets folder of this test

    std::unique_ptr<MainWindow>
    makeWindow(QSize size = QSize(1280, 800),
               MainWindow::PaceChoice pace = MainWindow::PaceChoice::TenTimes,
               double duration = 600.0)
    {
        test::WindowSetup setup;
        setup.pace = pace;
        setup.durationS = duration;
        setup.size = size;
        return test::makeMainWindow(m_runs.path(), setup);
    }

    /// A key press as the window system delivers it to whatever window has the focus.
    static void keyToFocus(QWidget *fallback, Qt::Key key, Qt::KeyboardModifiers mods = {})
    {
        QWindow *target = QGuiApplication::focusWindow();
        if (!target)
            target = fallback->window()->windowHandle();
        QTest::keyClick(target, key, mods);
        QCoreApplication::processEvents();
    }

    static void selectBackend(MainWindow &w, const QString &backend)
    {
        auto *box = child<QComboBox>(&w, "deviceBackend");
        const int i = box->findData(backend);
        if (i < 0)
            QSKIP("the fake device plugin (tests/devices) is not part of this build");
        box->setCurrentIndex(i);
    }

    /// Replaces a line edit's text by typing, as a user would.
    static void typeInto(QLineEdit *edit, const QString &text)
    {
        edit->setFocus();
        QTest::keyClick(edit, Qt::Key_A, Qt::ControlModifier);
        QTest::keyClick(edit, Qt::Key_Backspace);
        QTest::keyClicks(edit, text);
    }

    /// Types a file name into the open file dialog and presses Return.
    static void answerFileDialog(const QString &name)
    {
        QFileDialog *d = nullptr;
        QTRY_VERIFY((d = shownWindow<QFileDialog>("fileDialog")) != nullptr);
        auto *edit = d->findChild<QLineEdit *>(QStringLiteral("fileNameEdit"));
        QVERIFY(edit);
        typeInto(edit, name);
        QTest::keyClick(edit, Qt::Key_Return);
        QCoreApplication::processEvents();
    }

    static void runToTheEnd(MainWindow &w)
    {
        QTest::mouseClick(child<QPushButton>(&w, "start"), Qt::LeftButton);
        QVERIFY2(w.state() == MainWindow::RunState::Running, qPrintable(w.lastMessage()));
        QTRY_VERIFY_WITH_TIMEOUT(w.state() == MainWindow::RunState::Stopped, 60000);
        w.frame();
    }

    /// The values of every spin box and combo box of the window (what the wheel could edit).
    static QStringList fieldValues(MainWindow &w)
    {
        QStringList out;
        for (QAbstractSpinBox *s : w.findChildren<QAbstractSpinBox *>())
            out << s->objectName() + QLatin1Char('=') + s->text();
        for (QComboBox *c : w.findChildren<QComboBox *>())
            out << c->objectName() + QLatin1Char('=') + QString::number(c->currentIndex());
        return out;
    }

    /// Wheel notches at pos of widget, spontaneous, to the widget under the pointer there.
    static void wheelAt(QWidget *widget, QPoint pos, int notches)
    {
        QWidget *top = widget->window();
        const QPoint inTop = widget->mapTo(top, pos);
        QWidget *target = top->childAt(inTop);
        if (!target)
            target = widget;
        const QPoint local = target->mapFrom(top, inTop);
        for (int i = 0; i < std::abs(notches); ++i) {
            QWheelEvent ev(QPointF(local), QPointF(target->mapToGlobal(local)), QPoint(),
                           QPoint(0, notches > 0 ? 120 : -120), Qt::NoButton, Qt::NoModifier,
                           Qt::NoScrollPhase, false);
            QSpontaneKeyEvent::setSpontaneous(&ev);
            QApplication::instance()->notify(target, &ev);
        }
        QCoreApplication::processEvents();
    }

    /// The plot area of a plot in window coordinates.
    static QRectF areaInWindow(ui::PlotView *p)
    {
        const QRectF a = p->chart()->plotArea();
        const QPoint origin = p->mapTo(p->window(), QPoint(0, 0));
        return a.translated(origin);
    }

    /// Tick labels a dynamic-tick time axis shows over its range.
    static int tickLabels(const QValueAxis *axis)
    {
        const double step = axis->tickInterval(), anchor = axis->tickAnchor();
        if (!(step > 0))
            return axis->tickCount();
        const double first = std::ceil((axis->min() - anchor) / step - 1e-9);
        const double last = std::floor((axis->max() - anchor) / step + 1e-9);
        return static_cast<int>(last - first) + 1;
    }

    /// What of a tab's panel lies outside its scroll area's view or is cut: the tab scrolled
    /// sideways, a visible widget beyond the view's width, a one-line label, button or box
    /// whose text is wider than its room (cut or elided).
    static QStringList clipped(QScrollArea *area, QWidget *panel)
    {
        QStringList out;
        QWidget *view = area->viewport();
        if (const int over = area->horizontalScrollBar()->maximum(); over > 0) {
            QString widest;
            int most = 0;
            for (QWidget *c : panel->findChildren<QWidget *>())
                if (!c->isWindow() && c->isVisibleTo(panel) &&
                    c->minimumSizeHint().width() > most) {
                    most = c->minimumSizeHint().width();
                    widest = c->objectName() + QLatin1Char(' ') +
                             QString::fromLatin1(c->metaObject()->className());
                }
            out << QStringLiteral("the tab scrolls sideways by %1 px (its widest part: %2, %3 px)")
                       .arg(over)
                       .arg(widest)
                       .arg(most);
        }
        auto name = [](const QWidget *c) {
            const QString cls = QString::fromLatin1(c->metaObject()->className());
            return c->objectName().isEmpty() ? cls : c->objectName() + QLatin1Char(' ') + cls;
        };
        auto widest = [](const QFontMetrics &fm, const QString &text) {
            int width = 0;
            for (const QString &line : text.split(QLatin1Char('\n')))
                width = std::max(width, fm.horizontalAdvance(line));
            return width;
        };
        for (QWidget *c : panel->findChildren<QWidget *>()) {
            if (c->isWindow() || !c->isVisibleTo(panel) || c->width() <= 0)
                continue;
            const QPoint at = c->mapTo(view, QPoint(0, 0));
            if (at.x() < 0 || at.x() + c->width() > view->width())
                out << QStringLiteral("%1 spans x %2..%3, the view 0..%4")
                           .arg(name(c))
                           .arg(at.x())
                           .arg(at.x() + c->width())
                           .arg(view->width());
            int need = 0, room = 0;
            QString text;
            if (auto *l = qobject_cast<QLabel *>(c); l && !l->wordWrap()) {
                text = l->text();
                need = widest(l->fontMetrics(), text);
                room = l->contentsRect().width();
            } else if (auto *b = qobject_cast<QComboBox *>(c)) {
                QStyleOptionComboBox opt;
                opt.initFrom(b);
                opt.editable = b->isEditable();
                text = b->currentText();
                need = b->fontMetrics().horizontalAdvance(text);
                room =
                    b->style()
                        ->subControlRect(QStyle::CC_ComboBox, &opt, QStyle::SC_ComboBoxEditField, b)
                        .width();
            } else if (auto *p = qobject_cast<QPushButton *>(c)) {
                text = p->text();
                need = p->sizeHint().width();
                room = p->width();
            }
            if (need > room)
                out << QStringLiteral("%1 \"%2\" needs %3 px, has %4")
                           .arg(name(c), text)
                           .arg(need)
                           .arg(room);
        }
        return out;
    }

private slots:
    void initTestCase()
    {
        test::initTestApp("tst_gui_friction", FAKE_PLUGIN_DIR);
        QVERIFY(m_runs.isValid());
        QVERIFY(m_data.isValid());
        qputenv("XDG_DATA_HOME", m_data.path().toLocal8Bit()); // the user presets folder
        // As the application names itself (ui/gui_main.cpp): the platform adds this name to
        // every window title.
        QApplication::setApplicationDisplayName(QStringLiteral("RIASMC Tuner"));
    }

    // Ctrl+Q during a run on hardware asks (non-modally: Esc still E-STOPs at once while
    // the question is open, the run records on); Quit stops the run and keeps its record.
    void quitDuringAHardwareRunAsksAndEscStillStops()
    {
        auto w = makeWindow();
        selectBackend(*w, QStringLiteral("fake"));
        QTest::mouseClick(child<QPushButton>(w.get(), "start"), Qt::LeftButton);
        QVERIFY2(w->state() == MainWindow::RunState::Running, qPrintable(w->lastMessage()));
        QTRY_VERIFY_WITH_TIMEOUT(w->samplesSeen() > 20, 20000);
        QTest::keyClick(w->windowHandle(), Qt::Key_Q, Qt::ControlModifier);
        QCoreApplication::processEvents();
        QVERIFY(w->isVisible());
        QMessageBox *box = shownWindow<QMessageBox>("quitBox");
        QVERIFY2(box, "no question before quitting a hardware run");
        QVERIFY2(box->text().contains(QLatin1String("run on fake is stopped")),
                 qPrintable(box->text()));
        QVERIFY(!box->isModal());
        const long before = w->samplesSeen();
        QTRY_VERIFY_WITH_TIMEOUT(w->samplesSeen() > before + 10, 20000); // it records on
        // Esc with the question active: the E-STOP at once (and the question answered "no").
        box->activateWindow();
        QTest::keyClick(box, Qt::Key_Escape);
        QCoreApplication::processEvents();
        QVERIFY(w->session() && w->session()->engine().eStopLatched());
        QVERIFY(w->isVisible());
        QTRY_VERIFY(!shownWindow<QMessageBox>("quitBox"));
        // Asked again; Quit: the run ends, the record is kept, the window closes.
        const QString csv = w->runCsvPath();
        w->activateWindow();
        QVERIFY(QTest::qWaitForWindowActive(w.get()));
        QTest::keyClick(w->windowHandle(), Qt::Key_Q, Qt::ControlModifier);
        QCoreApplication::processEvents();
        QTRY_VERIFY((box = shownWindow<QMessageBox>("quitBox")) != nullptr);
        QAbstractButton *quit = nullptr;
        for (QAbstractButton *b : box->buttons())
            if (b->text() == QLatin1String("Quit"))
                quit = b;
        QVERIFY(quit);
        clickAt(quit);
        QTRY_VERIFY(!w->isVisible());
        QVERIFY(!w->session());
        QVERIFY(QFile::exists(csv));
        QVERIFY(test::readCsvFile(csv).rows.size() > 20);
    }

    // Quit with parameter edits not applied nor saved: asked, and the edits are kept as a
    // user preset that loads them again.
    void quitKeepsUnsavedEditsAsAUserPreset()
    {
        auto w = makeWindow();
        test::reveal(*w, child<QLineEdit>(w.get(), "epsilon"));
        typeInto(child<QLineEdit>(w.get(), "epsilon"), QStringLiteral("0.45"));
        QVERIFY(w->paramEditor()->canApply());
        QTest::keyClick(w->windowHandle(), Qt::Key_Q, Qt::ControlModifier);
        QCoreApplication::processEvents();
        QVERIFY(w->isVisible());
        QMessageBox *box = shownWindow<QMessageBox>("quitBox");
        QVERIFY2(box, "edits dropped without a question");
        QVERIFY2(box->text().contains(QLatin1String("user preset")), qPrintable(box->text()));
        QAbstractButton *quit = nullptr;
        for (QAbstractButton *b : box->buttons())
            if (b->text() == QLatin1String("Quit"))
                quit = b;
        QVERIFY(quit);
        clickAt(quit); // the box deletes itself
        QTRY_VERIFY(!w->isVisible());
        const QStringList kept = QDir(app::userPresetFolder())
                                     .entryList({QStringLiteral("*-unsaved-*.json")}, QDir::Files);
        QCOMPARE(kept.size(), 1);
        const QJsonObject preset =
            app::loadPreset(app::userPresetFolder() + QLatin1Char('/') + kept.first());
        QCOMPARE(preset.value(QStringLiteral("controller"))
                     .toObject()
                     .value(QStringLiteral("epsilon"))
                     .toDouble(),
                 0.45);
        QFile::remove(app::userPresetFolder() + QLatin1Char('/') + kept.first());
    }

    // The wheel and a drag zoom the plots while the run goes on (it keeps recording, the
    // view stays the user's); End follows again, Fit shows the whole run live. The wheel over
    // a plot reaches no field.
    void zoomAndPanLiveThenFollowAgain()
    {
        auto w = makeWindow(QSize(1280, 800), MainWindow::PaceChoice::TenTimes);
        ui::Dashboard *d = w->dashboard();
        d->setWindow(ui::Dashboard::Window::Seconds10);
        QTest::mouseClick(child<QPushButton>(w.get(), "start"), Qt::LeftButton);
        QTRY_VERIFY_WITH_TIMEOUT(d->store().lastTime() > 12.0, 30000);
        QVERIFY(d->following());
        const QStringList fields = fieldValues(*w);
        ui::PlotView *plot = child<ui::PlotView>(w.get(), "plotY");
        const double span = d->rangeEnd() - d->rangeStart();
        wheelAt(plot, plot->chart()->plotArea().center().toPoint(), 3); // zoom in on time
        QVERIFY2(!d->following(), "the wheel did not zoom the live view");
        const double t0 = d->rangeStart(), t1 = d->rangeEnd();
        QVERIFY2(t1 - t0 < 0.8 * span, qPrintable(QString::number(t1 - t0)));
        QCOMPARE(fieldValues(*w), fields); // no field took the wheel
        QVERIFY(child<QPushButton>(w.get(), "followPlots")->isVisible());
        // The run records on; the view stays where the user put it.
        const double last = d->store().lastTime();
        QTRY_VERIFY_WITH_TIMEOUT(d->store().lastTime() > last + 2.0, 30000);
        w->frame();
        QCOMPARE(d->rangeStart(), t0);
        QCOMPARE(d->rangeEnd(), t1);
        QCOMPARE(w->state(), MainWindow::RunState::Running);
        // End on the plot: the live data again, in the 10 s window.
        plot->setFocus();
        QTest::keyClick(plot, Qt::Key_End);
        w->frame();
        QVERIFY(d->following());
        QVERIFY(d->rangeEnd() >= d->store().lastTime() - 1e-9);
        QVERIFY(std::abs(d->rangeEnd() - d->rangeStart() - 10.0) < 1e-6);
        // A drag (rubber band) zooms live too; Fit: the whole run, following it.
        const QRectF area = plot->chart()->plotArea();
        const QPoint from(int(area.left() + area.width() * 0.3), int(area.top() + 10));
        const QPoint to(int(area.left() + area.width() * 0.6), int(area.bottom() - 10));
        QTest::mousePress(plot->viewport(), Qt::LeftButton, {}, from);
        QTest::mouseMove(plot->viewport(), (from + to) / 2);
        QTest::mouseMove(plot->viewport(), to);
        QTest::mouseRelease(plot->viewport(), Qt::LeftButton, {}, to);
        QCoreApplication::processEvents();
        QVERIFY2(!d->following(), "the drag did not zoom the live view");
        QVERIFY(d->rangeEnd() - d->rangeStart() < 5.0);
        QTest::mouseClick(child<QPushButton>(w.get(), "fitPlots"), Qt::LeftButton);
        w->frame();
        QVERIFY(d->following());
        QCOMPARE(d->window(), ui::Dashboard::Window::All);
        QVERIFY(d->rangeStart() <= d->store().firstTime() + 1e-9);
        QCOMPARE(fieldValues(*w).size(), fields.size());
        w->stopRun();
        QTRY_VERIFY_WITH_TIMEOUT(w->state() == MainWindow::RunState::Stopped, 20000);
    }

    // A 60 s window has at least four time labels at 1024x700, and the plot areas of each
    // column are aligned: the same time at the same x (the E-STOP's line too).
    void timeAxesLabelledAndAlignedInEachColumn()
    {
        auto w = makeWindow(QSize(1024, 700), MainWindow::PaceChoice::Fast, 90.0);
        runToTheEnd(*w);
        ui::Dashboard *d = w->dashboard();
        d->setWindow(ui::Dashboard::Window::Seconds60);
        for (int i = 0; i < 5; ++i) { // the margins follow the axes at the next layout
            w->frame();
            d->replot();
            QCoreApplication::processEvents();
        }
        QCOMPARE(d->rangeEnd() - d->rangeStart(), 60.0);
        const QList<ui::PlotView *> plots = d->plots();
        // The view follows the run (a new run's traces attached to the axes are not a zoom of
        // the user's): the value axis holds the output shown.
        QVERIFY(d->following());
        const ui::SeriesStore &store = d->store();
        double yMax = -1e300;
        for (std::size_t i = store.lowerBound(d->rangeStart()); i < store.size(); ++i)
            yMax = std::max(yMax, double(store.value(ui::SeriesStore::Y, i)) * d->displayScale());
        QVERIFY2(plots[0]->valueAxis()->max() >= yMax && plots[0]->valueAxis()->max() < 2 * yMax,
                 qPrintable(QStringLiteral("y up to %1, axis to %2")
                                .arg(yMax)
                                .arg(plots[0]->valueAxis()->max())));
        for (ui::PlotView *p : plots) {
            // Room for each label (Qt Charts elides labels that would touch).
            const QValueAxis *t = p->timeAxis();
            const double spacing =
                p->chart()->plotArea().width() * t->tickInterval() / (t->max() - t->min());
            const QString widest = QString::asprintf(qPrintable(t->labelFormat()), t->max());
            QVERIFY2(spacing >= QFontMetrics(t->labelsFont()).horizontalAdvance(widest) + 6,
                     qPrintable(p->objectName() +
                                QStringLiteral(": %1 px for '%2'").arg(spacing).arg(widest)));
        }
        for (ui::PlotView *p : plots)
            QVERIFY2(tickLabels(p->timeAxis()) >= 4,
                     qPrintable(p->objectName() + QStringLiteral(": %1 labels, step %2")
                                                      .arg(tickLabels(p->timeAxis()))
                                                      .arg(p->timeAxis()->tickInterval())));
        for (int column = 0; column < 2; ++column) {
            const QRectF first = areaInWindow(plots[column]);
            for (int i = column + 2; i < plots.size(); i += 2) {
                const QRectF a = areaInWindow(plots[i]);
                QVERIFY2(std::abs(a.left() - first.left()) <= 1.0 &&
                             std::abs(a.right() - first.right()) <= 1.0,
                         qPrintable(QStringLiteral("%1 [%2, %3] vs %4 [%5, %6]")
                                        .arg(plots[i]->objectName())
                                        .arg(a.left())
                                        .arg(a.right())
                                        .arg(plots[column]->objectName())
                                        .arg(first.left())
                                        .arg(first.right())));
            }
        }
    }

    // Save and Load preset open in the user presets folder; a preset saved there is in the
    // preset list; an FLC preset saved from a RIASMC one describes itself.
    void presetDialogsUseTheUserPresetsFolder()
    {
        auto w = makeWindow();
        QVERIFY(test::pickItem(child<QComboBox>(w.get(), "controllerType"), QStringLiteral("flc")));
        QCOMPARE(w->controllerType(), QStringLiteral("flc"));
        QTest::keyClick(w->windowHandle(), Qt::Key_S, Qt::ControlModifier);
        QFileDialog *d = nullptr;
        QTRY_VERIFY((d = shownWindow<QFileDialog>("fileDialog")) != nullptr);
        QCOMPARE(QDir(d->directory()).absolutePath(), QDir(app::userPresetFolder()).absolutePath());
        answerFileDialog(QStringLiteral("my-flc"));
        const QString saved = app::userPresetFolder() + QStringLiteral("/my-flc.json");
        QTRY_VERIFY(QFile::exists(saved));
        const QJsonObject preset = app::loadPreset(saved);
        const QString description = preset.value(QStringLiteral("description")).toString();
        QVERIFY2(description.contains(QLatin1String("FLC")), qPrintable(description));
        QVERIFY2(description != app::loadPreset(QStringLiteral("sma-setpoint-500g"))
                                    .value(QStringLiteral("description"))
                                    .toString(),
                 qPrintable(description));
        auto *presets = child<QComboBox>(w.get(), "preset");
        QVERIFY2(presets->findData(QStringLiteral("my-flc")) >= 0,
                 "the saved preset is not listed");
        QVERIFY(test::pickItem(presets, QStringLiteral("my-flc")));
        QCOMPARE(w->presetName(), QStringLiteral("my-flc"));
        QCOMPARE(w->controllerType(), QStringLiteral("flc"));
        w->activateWindow();
        QVERIFY(QTest::qWaitForWindowActive(w.get()));
        QTest::keyClick(w->windowHandle(), Qt::Key_O, Qt::ControlModifier);
        QTRY_VERIFY((d = shownWindow<QFileDialog>("fileDialog")) != nullptr);
        QCOMPARE(QDir(d->directory()).absolutePath(), QDir(app::userPresetFolder()).absolutePath());
        d->close();
        QFile::remove(saved);
    }

    // The overlay dialog offers the recorded runs by time, preset and controller (not
    // their files, no .events.csv, names whole); the one chosen is overlaid.
    void overlayDialogOffersRuns()
    {
        QTemporaryDir runs;
        auto w = makeWindow(QSize(1280, 800), MainWindow::PaceChoice::Fast, 5.0);
        w->setRunsFolder(runs.path());
        runToTheEnd(*w);
        QVERIFY(test::pickItem(child<QComboBox>(w.get(), "controllerType"), QStringLiteral("pid")));
        runToTheEnd(*w);
        test::reveal(*w, child<QPushButton>(w.get(), "openOverlay"));
        clickAt(child<QPushButton>(w.get(), "openOverlay"));
        QDialog *d = nullptr;
        QTRY_VERIFY((d = shownWindow<QDialog>("runDialog")) != nullptr);
        auto *list = child<QListWidget>(d, "runList");
        QCOMPARE(list->count(), 2);
        QCOMPARE(list->textElideMode(), Qt::ElideNone);
        for (int i = 0; i < list->count(); ++i) {
            const QString text = list->item(i)->text();
            QVERIFY2(!text.contains(QLatin1String(".csv")), qPrintable(text));
            QVERIFY2(text.contains(QLatin1String("sma-setpoint-500g")), qPrintable(text));
            QVERIFY2(
                QRegularExpression(QStringLiteral("^\\d{4}-\\d\\d-\\d\\d \\d\\d:\\d\\d:\\d\\d"))
                    .match(text)
                    .hasMatch(),
                qPrintable(text));
            QVERIFY2(list->visualItemRect(list->item(i)).width() >=
                         list->fontMetrics().horizontalAdvance(text),
                     qPrintable(text));
        }
        QVERIFY2(list->item(0)->text().contains(QLatin1String("pid")),
                 qPrintable(list->item(0)->text())); // newest first
        QVERIFY2(list->item(1)->text().contains(QLatin1String("riasmc")),
                 qPrintable(list->item(1)->text()));
        clickAt(list->viewport(), list->visualItemRect(list->item(1)).center());
        clickAt(child<QPushButton>(d, "overlayRun"));
        QTRY_COMPARE(w->dashboard()->overlayCount(), 1);
        QTRY_VERIFY(!shownWindow<QDialog>("runDialog"));
    }

    // Plots to PNG writes the title, the run's name, start, preset and controller into
    // the image (drawn above the plots, and in its text chunks).
    void plotsPngNamesTheRun()
    {
        auto w = makeWindow(QSize(1280, 800), MainWindow::PaceChoice::Fast, 5.0);
        runToTheEnd(*w);
        const QString run = QFileInfo(w->runCsvPath()).completeBaseName();
        test::reveal(*w, child<QPushButton>(w.get(), "savePng"));
        clickAt(child<QPushButton>(w.get(), "savePng"));
        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("plots.png"));
        answerFileDialog(path);
        QTRY_VERIFY(QFile::exists(path));
        QImageReader reader(path);
        const QString title = reader.text(QStringLiteral("Title"));
        const QString description = reader.text(QStringLiteral("Description"));
        QVERIFY2(title.contains(QLatin1String("sma-setpoint-500g")), qPrintable(title));
        QVERIFY2(title.contains(QLatin1String("riasmc")), qPrintable(title));
        QVERIFY2(description.contains(run), qPrintable(description));
        QVERIFY2(description.contains(QLatin1String("started 20")), qPrintable(description));
        const QImage image = reader.read();
        QVERIFY(!image.isNull());
        QWidget *grid = w->dashboard()->plots().first()->parentWidget();
        QVERIFY2(image.height() > grid->height() * image.devicePixelRatio() + 20,
                 qPrintable(QString::number(image.height())));
        int dark = 0; // the header's text, drawn above the plots
        for (int y = 0; y < 20; ++y)
            for (int x = 0; x < image.width() / 2; ++x)
                dark += qGray(image.pixel(x, y)) < 100;
        QVERIFY2(dark > 50, qPrintable(QString::number(dark)));
    }

    // A loaded tuned set shows 6 significant digits (not 17) and still stands for its
    // exact values: loaded and applied untouched, nothing is rounded.
    void tunedValuesReadableAndExact()
    {
        auto w = makeWindow();
        QVERIFY(
            test::pickItem(child<QComboBox>(w.get(), "preset"), QStringLiteral("tuned-riasmc")));
        QCOMPARE(w->presetName(), QStringLiteral("tuned-riasmc"));
        auto *gamma = child<QLineEdit>(w.get(), "gammaCoefficients");
        const QJsonArray exact = app::loadPreset(QStringLiteral("tuned-riasmc"))
                                     .value(QStringLiteral("controller"))
                                     .toObject()
                                     .value(QStringLiteral("gamma"))
                                     .toArray();
        QVERIFY(exact.size() >= 3);
        const QStringList shown = gamma->text().split(QStringLiteral(", "));
        QCOMPARE(shown.size(), exact.size());
        for (const QString &v : shown) {
            QString digits = v;
            digits.remove(QRegularExpression(QStringLiteral("e.*$"))).remove(QLatin1Char('-'));
            digits.remove(QLatin1Char('.'));
            while (digits.startsWith(QLatin1Char('0')))
                digits.remove(0, 1);
            QVERIFY2(digits.size() <= 6, qPrintable(gamma->text()));
        }
        QVERIFY(!w->paramEditor()->canApply()); // nothing edited by showing it shorter
        const ParamValues edited = *w->paramEditor()->editedValues();
        const int row = riasmcParamTable().find("gamma");
        for (int i = 0; i < exact.size(); ++i)
            QCOMPARE(edited.at(row)[i], exact[i].toDouble());
        // Typed, a value is what was typed.
        test::reveal(*w, gamma);
        typeInto(gamma, QStringLiteral("1, -0.9"));
        QVERIFY(w->paramEditor()->canApply());
        QCOMPARE(w->paramEditor()->editedValues()->at(row)[1], -0.9);
    }

    // With the default preset's fixed weights, the Γ row says why it is greyed and offers
    // online weights; one click makes Γ editable (an edit: applied with Apply).
    void gammaRowOffersOnlineWeights()
    {
        auto w = makeWindow();
        auto *gamma = child<QLineEdit>(w.get(), "gammaCoefficients");
        QVERIFY(!gamma->isEnabled());
        auto *use = child<QPushButton>(w.get(), "gammaUseMode");
        test::reveal(*w, use);
        QVERIFY(use->isVisible());
        QVERIFY2(use->text().contains(QLatin1String("online")), qPrintable(use->text()));
        auto *roots = child<QLabel>(w.get(), "gammaRoots");
        QVERIFY2(roots->text().contains(QLatin1String("fixed weights")), qPrintable(roots->text()));
        clickAt(use);
        QVERIFY(gamma->isEnabled());
        QVERIFY(!use->isVisible());
        QVERIFY(w->paramEditor()->canApply()); // an edit, not applied by itself
        QVERIFY(w->paramEditor()->appliedValues().number(riasmcParamTable().find("weights")) !=
                0.0);
    }

    // The window title names the preset; the application's name, which the platform adds
    // after it, is not repeated.
    void windowTitleNamesTheApplicationOnce()
    {
        auto w = makeWindow();
        QVERIFY2(w->windowTitle().contains(QLatin1String("sma-setpoint-500g")),
                 qPrintable(w->windowTitle()));
        QVERIFY2(!w->windowTitle().contains(QGuiApplication::applicationDisplayName()),
                 qPrintable(w->windowTitle()));
    }

    // The Device tab fits the side panel at the smallest window size and at 1600x1000, for
    // every backend: nothing beyond the tab's view on the right, no label, button or box
    // cut or elided. The tab is chosen with a click, the backend with keys on its box.
    void deviceTabFitsItsView_data()
    {
        QTest::addColumn<QSize>("size");
        QTest::addColumn<QString>("backend");
        for (const QSize size : {QSize(1024, 700), QSize(1600, 1000)})
            for (const char *backend : {"sim", "serial", "ethercat", "fake"})
                QTest::addRow("%dx%d %s", size.width(), size.height(), backend)
                    << size << QString::fromLatin1(backend);
    }

    void deviceTabFitsItsView()
    {
        QFETCH(QSize, size);
        QFETCH(QString, backend);
        auto w = makeWindow(size);
        QCOMPARE(w->size(), size);
        auto *tabs = child<QTabWidget>(w.get(), "sideTabs");
        int tab = -1;
        for (int i = 0; i < tabs->count(); ++i)
            if (tabs->widget(i)->isAncestorOf(w->devicePanel()))
                tab = i;
        QVERIFY(tab >= 0);
        clickAt(tabs->tabBar(), tabs->tabBar()->tabRect(tab).center());
        QCOMPARE(tabs->currentIndex(), tab);
        auto *box = child<QComboBox>(w.get(), "deviceBackend");
        const int wanted = box->findData(backend);
        if (wanted < 0)
            QSKIP("this backend is not part of this build");
        box->setFocus();
        QTest::keyClick(box, Qt::Key_Home);
        for (int i = 0; i < wanted; ++i)
            QTest::keyClick(box, Qt::Key_Down);
        QCOMPARE(box->currentData().toString(), backend);
        QTest::qWait(50); // laid out
        QScrollArea *area = nullptr;
        for (QScrollArea *a : w->findChildren<QScrollArea *>())
            if (a->widget() && a->widget()->isAncestorOf(box))
                area = a;
        QVERIFY(area);
        const QStringList problems = clipped(area, w->devicePanel());
        QVERIFY2(problems.isEmpty(), qPrintable(problems.join(QLatin1Char('\n'))));
    }
};

QTEST_MAIN(TstGuiFriction)
#include "tst_gui_friction.moc"
