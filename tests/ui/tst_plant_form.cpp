// The simulated plant's form: built from the plant's schema in core/
// (core/plant_schema.h) by the device form's builder (ui/settings_form.h), in place of the
// one-line JSON field; edited by typing, read-only while connected, carried into the run.
// The schema's ranges are checked against the plant factory's own checks.
#include "app/plant_json.h"
#include "app/run_session.h"
#include "core/plant_schema.h"
#include "core/plant_table.h"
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
    if (!app::readPlantSection(plant, &error))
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

    // One plant key, one range (issue 25 item 2): for every row of every plant's table, a
    // value is accepted or refused alike by the form (typed into its field), the JSON reader
    // (a preset's plant section) and the validator (the typed configuration); the form takes
    // exactly the row's range, the reader and the validator add the checks across rows.
    void everyPathAcceptsTheSameValues()
    {
        for (const std::string &type : plantSchemaTypes()) {
            const PlantConfig::Type t = *plantTypeFromName(type);
            const ParamTable &table = plantParamTable(t);
            const QString typeName = QString::fromStdString(type);
            ui::SettingsForm form(QStringLiteral("plant_"));
            form.build(plantSettingSpecs(type), {});
            form.show();
            PlantConfig base;
            base.type = t;
            for (int i = 0; i < table.size(); ++i) {
                const ParamSpec &row = table.spec(i);
                const QString key = QString::fromStdString(row.key);
                const bool integer = row.kind == ParamKind::Int;
                const double step =
                    integer ? 1.0 : std::max(1e-12, 1e-3 * std::abs(row.hi - row.lo));
                const double def = table.defaults().number(i);
                std::vector<double> probes{row.lo,        row.hi,        row.lo - step,
                                           row.hi + step, row.lo + step, row.hi - step};
                if (integer)
                    probes.push_back(def + 0.5);
                for (double v : probes) {
                    // Typed as decimals (a spin box refuses "2" of "2e-5" beyond its range).
                    const QString typed =
                        QString::number(v, 'f', integer ? (std::floor(v) == v ? 0 : 1) : 22);
                    v = typed.toDouble();
                    const QString what = typeName + QStringLiteral(" plant.") + key +
                                         QStringLiteral(" = ") + QString::number(v, 'g', 17);
                    const bool rowOk = !row.check(&v, 1).has_value();
                    // The validator: the typed configuration with the value set.
                    ParamValues values = plantValues(base);
                    values.set(i, v);
                    const bool validOk = !table.validate(values).has_value();
                    // The JSON reader.
                    QString error;
                    const bool jsonOk =
                        app::readPlantSection(
                            QJsonObject{{QStringLiteral("type"), typeName}, {key, v}}, &error)
                            .has_value();
                    QVERIFY2(jsonOk == validOk, qPrintable(what + QStringLiteral(": ") + error));
                    if (!rowOk)
                        QVERIFY2(!jsonOk && error.contains(QStringLiteral("plant.") + key),
                                 qPrintable(what + QStringLiteral(": ") + error));
                    // The form: typed into its field, taken or not.
                    QWidget *field = form.field(row.key);
                    QVERIFY2(field, qPrintable(what));
                    if (v == def)
                        continue;
                    QTest::keyClick(field, Qt::Key_A, Qt::ControlModifier);
                    QTest::keyClicks(field, typed);
                    QTest::keyClick(field, Qt::Key_Return);
                    const SettingValue shown = form.values().at(row.key);
                    const double got =
                        integer ? double(std::get<long long>(shown)) : std::get<double>(shown);
                    QVERIFY2((got == v) == rowOk,
                             qPrintable(what + QStringLiteral(": the form holds ") +
                                        QString::number(got, 'g', 17)));
                    form.build(plantSettingSpecs(type), {}); // back to the defaults
                    form.show();
                }
            }
            // An unknown key is refused, naming the keys the reader knows: the rows and the
            // schedules, nothing else.
            QString error;
            QVERIFY(!app::readPlantSection(
                QJsonObject{{QStringLiteral("type"), typeName}, {QStringLiteral("no_such_key"), 1}},
                &error));
            const QRegularExpressionMatch m =
                QRegularExpression(QStringLiteral("known: ([^)]*)\\)")).match(error);
            QVERIFY2(m.hasMatch(), qPrintable(error));
            const std::vector<std::string> schedules = plantScheduleKeys(type);
            for (const QString &known : m.captured(1).split(QStringLiteral(", "))) {
                const std::string k = known.toStdString();
                QVERIFY2(k == "type" || table.find(k) >= 0 ||
                             std::find(schedules.begin(), schedules.end(), k) != schedules.end(),
                         qPrintable(typeName + QStringLiteral(": ") + known));
            }
        }
    }

    // A former spelling still loads, with a notice naming the key to use; both at once are
    // refused.
    void formerSpellingsLoadWithANotice()
    {
        QString error;
        QStringList notices;
        const auto c =
            app::readPlantSection(QJsonObject{{QStringLiteral("type"), QStringLiteral("sma")},
                                              {QStringLiteral("diameter"), 3e-4}},
                                  &error, &notices);
        QVERIFY2(c, qPrintable(error));
        QCOMPARE(c->sma.diameter, 3e-4);
        QVERIFY2(notices.join(' ').contains(QLatin1String("plant.diameter_m")),
                 qPrintable(notices.join(' ')));
        QVERIFY(!app::readPlantSection(QJsonObject{{QStringLiteral("type"), QStringLiteral("sma")},
                                                   {QStringLiteral("diameter"), 3e-4},
                                                   {QStringLiteral("diameter_m"), 3e-4}},
                                       &error));
        QVERIFY2(error.contains(QLatin1String("give only plant.diameter_m")), qPrintable(error));
    }

    // A row added to a plant's table shows up in the form, the JSON reader, the validator and
    // the generated reference with no other change: the exercise adds "pulley_mass_kg".
    void addedPlantRowShowsUpEverywhere()
    {
        struct Rig
        {
            double loadKg = 0.5;
            double pulleyMass = 0.02;
        };
        auto table = [](bool withRow) {
            auto t = std::make_unique<ParamTableOf<Rig>>(
                "exercise", Rig{}, [](const Rig &) { return std::optional<ParamError>(); },
                "plant.");
            t->number("load_kg", "Load", &Rig::loadKg).range(0.0, 20.0, true).inUnit("kg");
            if (withRow)
                t->number("pulley_mass_kg", "Pulley mass", &Rig::pulleyMass)
                    .range(0.0, 1.0)
                    .inUnit("kg")
                    .helpText("the exercise's new row");
            return t;
        };
        const auto with = table(true);
        // Form.
        ui::SettingsForm form(QStringLiteral("plant_"));
        form.build(settingSpecsOf(*with), {});
        auto *field = qobject_cast<QDoubleSpinBox *>(form.field("pulley_mass_kg"));
        QVERIFY(field);
        QCOMPARE(field->suffix(), QStringLiteral(" kg"));
        QVERIFY(field->toolTip().contains(QLatin1String("new row")));
        QTest::keyClick(field, Qt::Key_A, Qt::ControlModifier);
        QTest::keyClicks(field, QStringLiteral("1.5"));
        QTest::keyClick(field, Qt::Key_Return);
        QVERIFY(std::get<double>(form.values().at("pulley_mass_kg")) != 1.5); // above 1: refused
        // JSON.
        const ParamValues read = app::readPlantRows(
            *with, QJsonObject{{QStringLiteral("pulley_mass_kg"), 0.3}}, with->defaults(), nullptr);
        QCOMPARE(with->toParams(read).pulleyMass, 0.3);
        QCOMPARE(table(false)->size() + 1, with->size());
        // Validator.
        ParamValues bad = with->defaults();
        bad.set(with->find("pulley_mass_kg"), 1.5);
        const auto e = with->validate(bad);
        QVERIFY(e);
        QCOMPARE(QString::fromStdString(e->message(with->prefix())),
                 QStringLiteral("plant.pulley_mass_kg = 1.5 is invalid: valid is 0 <= "
                                "pulley_mass_kg <= 1"));
        // Docs.
        QVERIFY(QString::fromStdString(plantTableMarkdown(*with))
                    .contains(QLatin1String("| `plant.pulley_mass_kg` | Pulley mass | 0 <= "
                                            "pulley_mass_kg <= 1 | kg | 0.02 | the exercise's "
                                            "new row |")));
    }

    // docs/plant-models.md holds each plant's table as generated from the rows (set
    // RIASMC_WRITE_DOCS=1 to rewrite them after adding a row).
    void referenceIsTheGeneratedTable()
    {
        const QString path = QStringLiteral(RIASMC_SOURCE_DIR "/docs/plant-models.md");
        QFile f(path);
        QVERIFY(f.open(QIODevice::ReadOnly));
        QString doc = QString::fromUtf8(f.readAll());
        f.close();
        bool rewrite = false;
        for (const std::string &type : plantSchemaTypes()) {
            const QString begin = QStringLiteral("<!-- rows of plant.type = %1 -->\n")
                                      .arg(QString::fromStdString(type));
            const QString end = QStringLiteral("<!-- end of rows -->");
            const int at = doc.indexOf(begin);
            QVERIFY2(at >= 0, qPrintable(begin));
            const int stop = doc.indexOf(end, at);
            QVERIFY(stop > at);
            const QString expected = QString::fromStdString(
                plantTableMarkdown(plantParamTable(*plantTypeFromName(type))));
            const QString actual = doc.mid(at + begin.size(), stop - at - begin.size());
            if (actual != expected && qEnvironmentVariableIsSet("RIASMC_WRITE_DOCS")) {
                doc.replace(at + begin.size(), actual.size(), expected);
                rewrite = true;
                continue;
            }
            QCOMPARE(actual, expected);
        }
        if (rewrite) {
            QVERIFY(f.open(QIODevice::WriteOnly | QIODevice::Truncate));
            f.write(doc.toUtf8());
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
        // Out of the range (> 0 kg): not taken; the field shows the value in use again.
        typeInto(*w, load, QStringLiteral("0"));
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
