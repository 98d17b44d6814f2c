// The parameter tables (core/param_table.h): one row per parameter drives validation, the
// preset's JSON in and out, the event-log diff, the live change through the engine and the
// editor's form. The exercise: a test-only controller whose table gains a row ("extra"),
// with no other edit anywhere, and every one of those consumers picks it up. Then the real
// tables: the RIASMC's round trip through a preset, and docs/parameters.md against the rows.
#include "app/engine/engine.h"
#include "app/engine/recorder.h"
#include "app/param_json.h"
#include "app/run_config.h"
#include "core/pid_controller.h"
#include "core/riasmc_controller.h"
#include "ui/files_tab.h"
#include "ui/param_editor.h"

#include "../engine/engine_test_util.h"

#include <QComboBox>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSignalSpy>
#include <QSpinBox>
#include <QtTest>

using namespace riasmc;

namespace {

/// A test-only controller's parameters.
struct ExerciseParams
{
    double gain = 1.0;
    int order = 2;
    bool fast = false;
    Poly poles{1.0, -0.5};
    double extra = 0.25; ///< the parameter added as the exercise
};

std::optional<ParamError> exerciseCrossCheck(const ExerciseParams &p)
{
    if (p.poles.size() > p.order + 1)
        return ParamError{"poles", formatPoly(p.poles), "at most order + 1 coefficients", {}};
    return std::nullopt;
}

/// The table; withExtra adds the exercise's row: the only place the new parameter appears.
std::unique_ptr<ParamTableOf<ExerciseParams>> exerciseTable(bool withExtra)
{
    using P = ExerciseParams;
    auto t = std::make_unique<ParamTableOf<P>>("exercise", P{}, exerciseCrossCheck);
    t->number("gain", "gain", &P::gain).range(0.0, 10.0, true, false).helpText("the gain");
    t->integer("order", "order", &P::order).range(1, 4).helpText("the order");
    t->choice("mode", "Mode", &P::fast, {"slow", "fast"}, true).helpText("slow or fast");
    t->polynomial("poles", "Π", &P::poles)
        .range(-1e9, 1e9)
        .helpText("a polynomial")
        .usedIn(1u << 1, "Π is not used when slow.");
    if (withExtra)
        t->number("extra", "extra", &P::extra)
            .range(0.0, 1.0)
            .inUnit("V")
            .symbolText("ξ")
            .helpText("the exercise's new parameter");
    return t;
}

/// A controller tuned through the table, as the engine sees every controller.
class ExerciseController final : public Controller
{
public:
    explicit ExerciseController(const ParamTableOf<ExerciseParams> &table) : m_table(table) {}
    const char *typeName() const override { return "exercise"; }
    double step(double y, double r) override { return m_p.gain * (r - y) + m_p.extra; }
    void reset() override {}
    void fillSample(Sample &) const override {}
    void overrideLastInput(double) override {}
    const ParamTable *paramTable() const override { return &m_table; }
    ParamValues paramValues() const override { return m_table.values(m_p); }
    std::optional<ParamError> checkParams(const ParamValues &v) const override
    {
        return m_table.validate(v);
    }
    void applyParams(const ParamValues &v) override { m_table.apply(v, m_p); }
    const ExerciseParams &params() const { return m_p; }

private:
    const ParamTableOf<ExerciseParams> &m_table;
    ExerciseParams m_p;
};

} // namespace

class TestParamTable : public QObject
{
    Q_OBJECT
private slots:
    void addedRowIsValidated()
    {
        const auto table = exerciseTable(true);
        QCOMPARE(table->size(), 5);
        QVERIFY(!table->validate(table->defaults()));
        ExerciseParams p;
        p.extra = 1.5;
        const auto e = table->validateParams(p);
        QVERIFY(e.has_value());
        QCOMPARE(QString::fromStdString(e->message("controller.")),
                 QStringLiteral("controller.extra = 1.5 is invalid: valid is 0 <= extra <= 1"));
        p.extra = std::nan("");
        QVERIFY(table->validateParams(p));
        // The rows before it and the check across rows still act.
        p = ExerciseParams{};
        p.poles = Poly{1, 0, 0, 0};
        QVERIFY(table->validateParams(p)->message().find("poles") == 0);
        // A set of the table without the row has another layout: refused, not misread.
        QVERIFY(table->validate(exerciseTable(false)->defaults()).has_value());
    }

    void addedRowGoesThroughJson()
    {
        const auto table = exerciseTable(true);
        QJsonObject controller;
        controller[QStringLiteral("extra")] = 0.75;
        controller[QStringLiteral("mode")] = QStringLiteral("fast");
        const ParamValues v = app::readParams(*table, controller, table->defaults());
        QCOMPARE(table->toParams(v).extra, 0.75);
        QVERIFY(table->toParams(v).fast);
        QJsonObject out;
        app::writeParams(*table, v, out);
        QCOMPARE(out.value(QStringLiteral("extra")).toDouble(), 0.75);
        QCOMPARE(out.value(QStringLiteral("mode")).toString(), QStringLiteral("fast"));
        QCOMPARE(out.value(QStringLiteral("poles")).toArray().size(), 2);
        QVERIFY(app::readParams(*table, out, table->defaults()) == v); // round trip
        // A value of the wrong kind is refused naming the key.
        controller[QStringLiteral("extra")] = QStringLiteral("high");
        try {
            app::readParams(*table, controller, table->defaults());
            QFAIL("a string for a number was accepted");
        } catch (const app::ConfigError &e) {
            QVERIFY2(e.message.startsWith(QStringLiteral("controller.extra = \"high\" is invalid")),
                     qPrintable(e.message));
        }
    }

    void addedRowIsDiffedAndAppliedLive()
    {
        const auto table = exerciseTable(true);
        ExerciseController controller(*table);
        Section5Plant plant(0.0, 1, 0.001);
        PlantIo io(plant);
        const Reference ref = Reference::paperSquare();
        EngineConfig ec;
        ec.samplePeriod = 0.001;
        ec.cycles = 2000;
        ec.pacing.mode = Pacing::Mode::RealTime;
        ec.requestRealtime = false;
        Engine engine(controller, io, ref, ec);
        SpscRing<Sample> &ring = engine.addSampleConsumer();
        Engine::EventChannel &events = engine.addEventConsumer();
        engine.start();
        ParamValues v = engine.currentParams();
        v.set(table->find("extra"), 2.0); // out of range: refused off the loop
        const auto refused = engine.submitParams(v);
        QVERIFY(refused && refused->name == "extra");
        v.set(table->find("extra"), 0.5);
        QVERIFY(!engine.submitParams(v));
        test::drainUntilDone(engine, ring);
        QCOMPARE(controller.params().extra, 0.5);
        bool appliedLogged = false, refusedLogged = false;
        for (const EngineEvent &e : test::allEvents(events)) {
            const auto changes = Recorder::diffParams(e);
            if (e.kind == EngineEvent::Kind::ParamsApplied) {
                QCOMPARE(int(changes.size()), 1);
                QCOMPARE(QString::fromStdString(changes[0][0]), QStringLiteral("controller.extra"));
                QCOMPARE(QString::fromStdString(changes[0][1]), QStringLiteral("0.25"));
                QCOMPARE(QString::fromStdString(changes[0][2]), QStringLiteral("0.5"));
                // The plots' marker names the row by its symbol.
                QCOMPARE(ui::describeEvent(e).label, QStringLiteral("ξ applied"));
                appliedLogged = true;
            }
            if (e.kind == EngineEvent::Kind::ParamsRefused)
                refusedLogged = changes.size() == 1 && changes[0][2] == "2" &&
                                QString(e.text).contains("controller.extra = 2");
        }
        QVERIFY(appliedLogged);
        QVERIFY(refusedLogged);
    }

    void markersNameTheRowsBySymbol()
    {
        // The RIASMC's rows by their symbols, the PID's (no symbols) by the key's last part.
        EngineEvent e;
        e.kind = EngineEvent::Kind::ParamsApplied;
        e.table = &riasmcParamTable();
        RiasmcParams p;
        e.before = riasmcParamTable().values(p);
        p.epsilon = 1.0;
        p.qFixed = Poly{0.02};
        e.after = riasmcParamTable().values(p);
        QCOMPARE(ui::describeEvent(e).label, QStringLiteral("ε, Q̂′ applied"));
        e.table = &pidParamTable();
        PidParams pid;
        e.before = pidParamTable().values(pid);
        pid.kp = 20.0;
        e.after = pidParamTable().values(pid);
        QCOMPARE(ui::describeEvent(e).label, QStringLiteral("kp applied"));
    }

    void addedRowIsInTheEditorsForm()
    {
        const auto table = exerciseTable(true);
        ui::ParamEditor editor;
        editor.setTable(*table);
        editor.show();
        auto *extra = editor.findChild<QLineEdit *>(QStringLiteral("exercise_extra"));
        QVERIFY(extra);
        QCOMPARE(extra->text(), QStringLiteral("0.25"));
        QVERIFY(extra->toolTip().contains(QLatin1String("new parameter")));
        QVERIFY(extra->toolTip().contains(QLatin1String("[V]")));
        QVERIFY(editor.findChild<QSpinBox *>(QStringLiteral("exercise_order")));
        QVERIFY(editor.findChild<QLineEdit *>(QStringLiteral("exercise_polesPoles")) == nullptr);
        auto *poles = editor.findChild<QLineEdit *>(QStringLiteral("exercise_poles"));
        QVERIFY(poles);
        // The mode row greys the row it does not use, with the row's reason.
        QVERIFY(!poles->isEnabled());
        QCOMPARE(poles->toolTip(), QStringLiteral("Π is not used when slow."));
        editor.findChild<QComboBox *>(QStringLiteral("exercise_mode"))->setCurrentIndex(1);
        QVERIFY(poles->isEnabled());
        // A refused value names the key and the range; a valid one is applied with the row.
        extra->setFocus();
        extra->selectAll();
        QTest::keyClicks(extra, QStringLiteral("3"));
        QVERIFY2(editor.reason().contains(QLatin1String("controller.extra = 3 is invalid")),
                 qPrintable(editor.reason()));
        QVERIFY(!editor.canApply());
        extra->selectAll();
        QTest::keyClicks(extra, QStringLiteral("0.5"));
        QVERIFY(editor.canApply());
        QSignalSpy spy(&editor, &ui::ParamEditor::applyRequested);
        QTest::mouseClick(editor.findChild<QPushButton *>(QStringLiteral("exercise_applyParams")),
                          Qt::LeftButton);
        QCOMPARE(spy.count(), 1);
        const auto applied = qvariant_cast<ParamValues>(spy.at(0).at(0));
        QCOMPARE(table->toParams(applied).extra, 0.5);
        QVERIFY(table->toParams(applied).fast);
        // The JSON entry point (the Tuning tab's): values into the fields as edits.
        editor.markApplied(applied);
        QJsonObject c;
        c[QStringLiteral("extra")] = 0.125;
        QVERIFY(editor.loadJson(c));
        QCOMPARE(extra->text(), QStringLiteral("0.125"));
        QVERIFY(editor.canApply());
    }

    void riasmcTableRoundTripsThroughAPreset()
    {
        // Every row of the RIASMC's table is a preset key: written from a set, read back
        // by the preset reader (with its schema) to the same set.
        RiasmcParams p;
        p.epsilon = 0.3;
        p.fixedWeights = true;
        p.uMax = 0.4;
        const ParamValues v = riasmcParamTable().values(p);
        QJsonObject controller;
        app::writeParams(riasmcParamTable(), v, controller);
        QVERIFY(!controller.contains(QStringLiteral("u_min"))); // -inf: no limit, no key
        QJsonObject preset;
        preset[QStringLiteral("controller")] = controller;
        const app::RunConfig config = app::buildRunConfig(preset);
        QVERIFY(riasmcParamTable().values(config.riasmc) == v);
        QCOMPARE(config.weights, QStringLiteral("fixed"));
        // The weight mode's keys beside the rows: placed weights from a model-built Γ.
        QJsonObject placed = controller;
        placed[QStringLiteral("weights")] = QStringLiteral("placed");
        placed[QStringLiteral("placement_radius")] = 0.9;
        preset[QStringLiteral("controller")] = placed;
        QVERIFY(app::buildRunConfig(preset).riasmc.fixedWeights);
        placed.remove(QStringLiteral("placement_radius"));
        placed[QStringLiteral("placement_gamma")] = QJsonArray{1.0, -0.9};
        preset[QStringLiteral("controller")] = placed;
        QCOMPARE(app::buildRunConfig(preset).weights, QStringLiteral("placed"));
        // A table refusal reads the same in the preset reader.
        controller[QStringLiteral("epsilon")] = 2.5;
        preset[QStringLiteral("controller")] = controller;
        try {
            app::buildRunConfig(preset);
            QFAIL("epsilon 2.5 was accepted");
        } catch (const app::ConfigError &e) {
            QVERIFY2(e.message.contains(QLatin1String("controller.epsilon = 2.5 is invalid")),
                     qPrintable(e.message));
        }
    }

    void parameterReferenceMatchesTheTables()
    {
        QFile f(QStringLiteral(RIASMC_SOURCE_DIR "/docs/parameters.md"));
        QVERIFY(f.open(QIODevice::ReadOnly));
        const QString doc = QString::fromUtf8(f.readAll());
        for (const ParamTable *table : app::paramTables()) {
            const QString heading = QStringLiteral("## controller.type = %1")
                                        .arg(QString::fromStdString(table->name()));
            const int at = doc.indexOf(heading);
            QVERIFY2(at >= 0, qPrintable(heading));
            const int next = doc.indexOf(QStringLiteral("\n## "), at + heading.size());
            const QString section = doc.mid(at, next < 0 ? -1 : next - at);
            for (const ParamSpec &row : table->specs()) {
                const QString key =
                    QStringLiteral("`controller.%1`").arg(QString::fromStdString(row.key));
                const int line = section.indexOf(key);
                QVERIFY2(line >= 0, qPrintable(heading + QStringLiteral(": ") + key));
                const QString text =
                    section.mid(line, section.indexOf(QLatin1Char('\n'), line) - line);
                if (!row.unit.empty())
                    QVERIFY2(text.contains(QString::fromStdString(row.unit)),
                             qPrintable(key + QStringLiteral(" unit ") +
                                        QString::fromStdString(row.unit)));
            }
        }
    }
};

QTEST_MAIN(TestParamTable)
#include "tst_param_table.moc"
