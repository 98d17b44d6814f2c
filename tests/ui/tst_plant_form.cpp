// The simulated plant's form: built from the plant's schema in core/
// (core/plant_schema.h) by the device form's builder (ui/settings_form.h), in place of the
// one-line JSON field; edited by typing, read-only while connected, carried into the run.
// The schema's ranges are checked against the plant factory's own checks.
#include "app/run_session.h"
#include "core/plant_schema.h"
#include "devices/sim/plant_section.h"
#include "tests/common/gui_fixture.h"
#include "ui/device_panel.h"
#include "ui/main_window.h"
#include "ui/plant_form.h"
#include "ui/settings_form.h"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QJsonArray>
#include <QLabel>
#include <QLineEdit>
#include <QRegularExpression>
#include <QScrollArea>
#include <QSpinBox>
#include <QStandardPaths>
#include <QTabWidget>
#include <QTemporaryDir>
#include <QtTest>

using namespace riasmc;
using riasmc::test::child;
using riasmc::test::clickAt;
using riasmc::test::reveal;
using riasmc::ui::MainWindow;

namespace {

/// The plant section's refusal ("" when valid), as the sim backend reads it.
QString plantRefusal(const QJsonObject &plant)
{
    QString error;
    if (!sim::readPlantSection(plant, &error))
        return error.isEmpty() ? QStringLiteral("refused") : error;
    return QString();
}

} // namespace

class TstPlantForm : public QObject
{
    Q_OBJECT

    QTemporaryDir m_runs;

    /// Types text into a field as a user does: click, select all, type, Tab.
    static void typeInto(MainWindow &w, QWidget *field, const QString &text)
    {
        reveal(w, field);
        clickAt(field);
        QVERIFY(field->hasFocus());
        QTest::keyClick(field, Qt::Key_A, Qt::ControlModifier);
        QTest::keyClicks(field, text);
        QTest::keyClick(field, Qt::Key_Tab);
    }

    std::unique_ptr<MainWindow> makeWindow(const QString &preset)
    {
        return test::makeMainWindow(m_runs.path(), {preset, MainWindow::PaceChoice::Fast});
    }

private slots:
    void initTestCase()
    {
        test::initTestApp("tst_plant_form");
        QVERIFY(m_runs.isValid());
    }

    // The schema's defaults and range ends are accepted by the plant factory, a step beyond
    // them refused (where the form is not deliberately stricter); every scalar key the factory
    // knows is in the schema (the rest are the disturbance schedules).
    void schemaAgreesWithThePlantFactory()
    {
        for (const std::string &type : plantSchemaTypes()) {
            const QString t = QString::fromStdString(type);
            const std::vector<SettingSpec> specs = plantSettingSpecs(type);
            QVERIFY(specs.size() > 1);
            QCOMPARE(QString::fromStdString(specs.front().key), QStringLiteral("type"));
            for (const SettingSpec &spec : specs) {
                if (spec.key == "type")
                    continue;
                const QString key = QString::fromStdString(spec.key);
                QVERIFY2(spec.hasRange, qPrintable(key));
                auto check = [&](double v) {
                    return plantRefusal(QJsonObject{{QStringLiteral("type"), t}, {key, v}});
                };
                const double def = spec.type == SettingSpec::Type::Int
                                       ? double(std::get<long long>(spec.defaultValue))
                                       : std::get<double>(spec.defaultValue);
                QVERIFY2(check(def).isEmpty(), qPrintable(t + " " + key + ": " + check(def)));
                QVERIFY2(check(spec.min).isEmpty(), qPrintable(key + ": " + check(spec.min)));
                if (key != QLatin1String("load_kg")) // 20 kg: valid, but above the wire's stress
                    QVERIFY2(check(spec.max).isEmpty(), qPrintable(key + ": " + check(spec.max)));
                const double step = spec.type == SettingSpec::Type::Int
                                        ? 1.0
                                        : std::max(1e-6, 1e-3 * std::abs(spec.max));
                // The form is stricter than the factory for the seed (a spin box's integers),
                // and, for the SMA rig, the load, the wire's diameter and length and the sample
                // period (beyond them the default integration substeps do not hold);
                // elsewhere its bounds are the factory's.
                const bool stricter =
                    spec.key == "seed" ||
                    (type == "sma" && (spec.key == "load_kg" || spec.key == "diameter_m" ||
                                       spec.key == "length_m" || spec.key == "sample_period_s"));
                if (!stricter)
                    QVERIFY2(!check(spec.max + step).isEmpty(), qPrintable(key + " above its max"));
                // An open lower bound (> 0) shows as its smallest form value.
                const double below = spec.min > 0 && spec.min <= 1e-6 ? 0.0 : spec.min - step;
                if (!stricter)
                    QVERIFY2(!check(below).isEmpty(), qPrintable(key + " below its min"));
            }
            // The factory lists the keys it knows when it refuses an unknown one.
            const QString error = plantRefusal(
                QJsonObject{{QStringLiteral("type"), t}, {QStringLiteral("no_such_key"), 1}});
            const QRegularExpressionMatch m =
                QRegularExpression(QStringLiteral("known: ([^)]*)\\)")).match(error);
            QVERIFY2(m.hasMatch(), qPrintable(error));
            const std::vector<std::string> schedules = plantScheduleKeys(type);
            for (const QString &known : m.captured(1).split(QStringLiteral(", "))) {
                const std::string k = known.toStdString();
                const bool inSchema = std::any_of(specs.begin(), specs.end(),
                                                  [&](const SettingSpec &s) { return s.key == k; });
                const bool schedule =
                    std::find(schedules.begin(), schedules.end(), k) != schedules.end();
                QVERIFY2(inSchema || schedule, qPrintable(t + ": " + known + " has no field"));
            }
        }
    }

    // The sim backend shows the plant's form (no JSON line); typing a value changes the plant
    // of the run and keeps the scenario's disturbances; the form is locked while connected.
    void simulatedPlantEditedInItsForm()
    {
        auto w = makeWindow(QStringLiteral("sma-load-200g"));
        QCOMPARE(w->devicePanel()->backend(), QStringLiteral("sim"));
        QVERIFY(!w->findChild<QLineEdit *>(QStringLiteral("device_plant_json")));
        auto *form = child<ui::PlantForm>(w.get(), "plantForm");
        QVERIFY(form->isVisible() || !form->isHidden());
        auto *type = child<QComboBox>(w.get(), "plant_type");
        QCOMPARE(type->currentText(), QStringLiteral("sma"));
        auto *load = child<QDoubleSpinBox>(w.get(), "plant_load_kg");
        QCOMPARE(load->suffix(), QStringLiteral(" kg"));
        const QJsonObject before = w->effectivePreset().value(QLatin1String("plant")).toObject();
        QVERIFY(!before.value(QLatin1String("load_events")).toArray().isEmpty());
        QVERIFY2(child<QLabel>(w.get(), "plantSchedules")
                     ->text()
                     .contains(QLatin1String("load +0.2 kg")),
                 qPrintable(child<QLabel>(w.get(), "plantSchedules")->text()));
        QVERIFY(w->modifications().isEmpty());

        typeInto(*w, load, QStringLiteral("0.7"));
        QCOMPARE(load->value(), 0.7);
        QCOMPARE(load->text(), QStringLiteral("0.7 kg")); // as typed, not padded or rounded
        // Below the range (50 g): not taken; the field shows the value in use again.
        typeInto(*w, load, QStringLiteral("0.01"));
        QCOMPARE(load->value(), 0.7);
        QCOMPARE(load->text(), QStringLiteral("0.7 kg"));
        const QJsonObject plant = w->effectivePreset().value(QLatin1String("plant")).toObject();
        QCOMPARE(plant.value(QLatin1String("load_kg")).toDouble(), 0.7);
        QCOMPARE(plant.value(QLatin1String("load_events")),
                 before.value(QLatin1String("load_events")));
        QCOMPARE(plant.value(QLatin1String("convection")),
                 before.value(QLatin1String("convection")));
        QTRY_VERIFY2_WITH_TIMEOUT(
            w->modifications().join(QLatin1Char('\n')).contains(QLatin1String("plant.load_kg")),
            qPrintable(w->modifications().join(QLatin1Char('\n'))), 5000);

        // Connect configures the plant from the form; the form is then read-only.
        QVERIFY(w->connectDevice());
        QCOMPARE(w->session()->config().plantJson.value(QLatin1String("load_kg")).toDouble(), 0.7);
        QVERIFY(!load->isEnabled());
        QVERIFY(!type->isEnabled());
        w->disconnectDevice();
        QVERIFY(load->isEnabled());
    }

    // Another plant type: the form follows with that plant's own settings and defaults.
    void plantTypeChoiceRebuildsTheForm()
    {
        auto w = makeWindow(QStringLiteral("sma-setpoint-500g"));
        auto *type = child<QComboBox>(w.get(), "plant_type");
        reveal(*w, type);
        type->setFocus();
        const int section5 = type->findText(QStringLiteral("paper-section5"));
        QVERIFY(section5 >= 0);
        // Keyboard choice on the focused combo (Home: the first entry).
        while (type->currentIndex() != section5)
            QTest::keyClick(type, section5 < type->currentIndex() ? Qt::Key_Up : Qt::Key_Down);
        QTRY_VERIFY(!w->findChild<QWidget *>(QStringLiteral("plant_load_kg")));
        auto *noise = child<QDoubleSpinBox>(w.get(), "plant_noise_std");
        QCOMPARE(noise->value(), 0.05);
        const QJsonObject plant = w->effectivePreset().value(QLatin1String("plant")).toObject();
        QCOMPARE(plant.value(QLatin1String("type")).toString(), QStringLiteral("paper-section5"));
        QVERIFY(!plant.contains(QLatin1String("load_events")));
        QVERIFY(plantRefusal(plant).isEmpty());
    }
};

QTEST_MAIN(TstPlantForm)
#include "tst_plant_form.moc"
