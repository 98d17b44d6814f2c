#include "app/run_config.h"

#include "app/file_names.h"
#include "app/json_reader.h"
#include "app/output_paths.h"
#include "app/param_json.h"
#include "app/weights.h"

#include "app/plant_json.h"
#include "core/diophantine.h"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QLocale>
#include <QRegularExpression>
#include <cmath>
#include <deque>
#include <functional>
#include <memory>

namespace riasmc::app {

namespace {

/// A kind of JSON value a key takes: what a refusal says is expected, and the test of a
/// value. One row per kind: Kind::Number, Kind::Int, ... (defined below).
struct Kind
{
    const char *expected;
    bool (*accepts)(const QJsonValue &);

    static const Kind Number, Int, String, NumberArray, Object, Bool;
};

const Kind Kind::Number{"a number", [](const QJsonValue &v) {
                            return v.isDouble() ||
                                   (v.isString() && (v.toString() == QLatin1String("inf") ||
                                                     v.toString() == QLatin1String("-inf")));
                        }};
const Kind Kind::Int{"an integer", [](const QJsonValue &v) {
                         return v.isDouble() && std::floor(v.toDouble()) == v.toDouble() &&
                                std::abs(v.toDouble()) < 9.0e15;
                     }};
const Kind Kind::String{"a string", [](const QJsonValue &v) { return v.isString(); }};
const Kind Kind::NumberArray{"an array of numbers", [](const QJsonValue &v) {
                                 if (!v.isArray())
                                     return false;
                                 for (const QJsonValue &e : v.toArray())
                                     if (!e.isDouble())
                                         return false;
                                 return true;
                             }};
const Kind Kind::Object{"an object", [](const QJsonValue &v) { return v.isObject(); }};
const Kind Kind::Bool{"true or false", [](const QJsonValue &v) { return v.isBool(); }};

struct KeySpec
{
    const char *key;
    Kind kind;
    const char *help;
    std::function<std::optional<QString>(const QJsonValue &)> check; ///< extra checks
};

std::optional<QString> oneOf(const QJsonValue &v, const QStringList &choices)
{
    if (!choices.contains(v.toString()))
        return QStringLiteral("one of ") + choices.join(QStringLiteral(", "));
    return std::nullopt;
}

std::optional<QString> positive(const QJsonValue &v)
{
    if (!(v.toDouble() > 0.0))
        return QStringLiteral("a number > 0");
    return std::nullopt;
}

std::optional<QString> nonNegative(const QJsonValue &v)
{
    if (!(v.toDouble() >= 0.0))
        return QStringLiteral("a number >= 0");
    return std::nullopt;
}

// riasmc-fixed, riasmc-fixed-placed and riasmc-fixed-model: riasmc with a weight mode
// (app/weights.h), kept for old presets.
const QStringList kControllerTypes = {QStringLiteral("riasmc"),
                                      QStringLiteral("riasmc-fixed"),
                                      QStringLiteral("riasmc-fixed-placed"),
                                      QStringLiteral("riasmc-fixed-model"),
                                      QStringLiteral("flc"),
                                      QStringLiteral("pid"),
                                      QStringLiteral("excitation")};
const QStringList kWeightModes = {QStringLiteral("online"), QStringLiteral("fixed"),
                                  QStringLiteral("placed")};

/// The controller's parameters: one key per row of each controller's table.
void addTableKeys(std::vector<KeySpec> &specs)
{
    for (const ParamTable *table : paramTables()) {
        for (const ParamSpec &row : table->specs()) {
            const std::string key = "controller." + row.key;
            bool known = false;
            for (const KeySpec &s : specs)
                known = known || key == s.key;
            if (known) // u_min, u_max: the same key in several tables; weights: above
                continue;
            static std::deque<std::string> texts; // KeySpec's pointers point into it
            texts.push_back(key);
            const char *name = texts.back().c_str();
            texts.push_back(row.help);
            const char *help = texts.back().c_str();
            const Kind kind = row.kind == ParamKind::Int      ? Kind::Int
                              : row.kind == ParamKind::Number ? Kind::Number
                              : row.kind == ParamKind::List   ? Kind::NumberArray
                                                              : Kind::String;
            specs.push_back({name, kind, help, {}});
        }
    }
}

const std::vector<KeySpec> &schema()
{
    static const std::vector<KeySpec> specs = [] {
        std::vector<KeySpec> list = {
            {"name", Kind::String, "preset name", {}},
            {"description", Kind::String, "one-line description", {}},
            {"controller.type", Kind::String, "controller",
             [](const QJsonValue &v) { return oneOf(v, kControllerTypes); }},
            // The weight mode: the RIASMC table's "weights" row, and "placed" (solved once).
            {"controller.weights", Kind::String, "weight mode",
             [](const QJsonValue &v) { return oneOf(v, kWeightModes); }},
            {"controller.placement_gamma", Kind::NumberArray, "Gamma of the placed weights", {}},
            {"controller.placement_radius", Kind::Number,
             "radius of the slow roots of a placement Gamma built from the model",
             [](const QJsonValue &v) -> std::optional<QString> {
                 if (!(v.toDouble() >= 0.0 && v.toDouble() < 1.0))
                     return QStringLiteral("a number in [0, 1)");
                 return std::nullopt;
             }},
            {"scenario.steps", Kind::Int, "run length in samples", positive},
            {"scenario.duration_s", Kind::Number, "run length in seconds", positive},
            {"scenario.metrics_from_s", Kind::Number, "metrics ignore samples before this time",
             nonNegative},
            {"scenario.reference", Kind::Object, "reference signal", {}},
            {"scenario.sample_period_s", Kind::Number, "sample period of the loop (hardware)",
             positive},
            {"device.type",
             Kind::String,
             "device backend (a plugin: see riasmc-tuner devices)",
             {}},
            {"safety.slew_rate", Kind::Number,
             "largest change of the output per second (0: no limit)", nonNegative},
            {"safety.watchdog_cycles", Kind::Int,
             "stale measurements in a row that end the run (0: no watchdog)", nonNegative},
        };
        addTableKeys(list);
        return list;
    }();
    return specs;
}

const KeySpec *findSpec(const QString &key)
{
    for (const KeySpec &s : schema())
        if (key == QLatin1String(s.key))
            return &s;
    return nullptr;
}

[[noreturn]] void fail(const QString &message)
{
    throw ConfigError{message};
}

Poly toPoly(const QJsonValue &v, const QString &key)
{
    const QJsonArray a = v.toArray();
    if (a.size() > Poly::kCapacity)
        fail(key + QStringLiteral(" = ") + jsonText(v) + QStringLiteral(" is invalid: at most ") +
             QString::number(Poly::kCapacity) + QStringLiteral(" coefficients"));
    Poly p;
    p.resize(static_cast<int>(a.size()));
    for (int i = 0; i < a.size(); ++i)
        p.coef(i) = a[i].toDouble();
    return p;
}

void collectKeys(const QJsonObject &obj, const QString &prefix, QStringList &out)
{
    for (auto it = obj.begin(); it != obj.end(); ++it) {
        const QString key = prefix.isEmpty() ? it.key() : prefix + QLatin1Char('.') + it.key();
        if (it.value().isObject() && !findSpec(key))
            collectKeys(it.value().toObject(), key, out);
        else
            out << key;
    }
}

} // namespace

QString jsonText(const QJsonValue &value)
{
    if (value.isUndefined())
        return QStringLiteral("(missing)");
    QJsonArray wrapper;
    wrapper.append(value);
    QString text = QString::fromUtf8(QJsonDocument(wrapper).toJson(QJsonDocument::Compact));
    text = text.mid(1, text.size() - 2);
    if (value.isArray())
        text.replace(QLatin1Char(','), QStringLiteral(", "));
    return text;
}

QString userPresetFolder()
{
    QString base = qEnvironmentVariable("XDG_DATA_HOME");
    if (base.isEmpty() || !QDir::isAbsolutePath(base)) // the XDG rule: relative is ignored
        base = QDir::homePath() + QStringLiteral("/.local/share");
    return base + QStringLiteral("/riasmc-tuner/presets");
}

namespace {

QList<QPair<QString, QString>> presetsIn(const QString &folder, const QString &suffix)
{
    QList<QPair<QString, QString>> list;
    const QDir dir(folder);
    for (const QString &file : dir.entryList({QStringLiteral("*.json")}, QDir::Files, QDir::Name)) {
        QString description;
        try {
            description = readJsonObjectFile(dir.filePath(file), file)
                              .value(QStringLiteral("description"))
                              .toString();
            if (description.isEmpty())
                description = QStringLiteral("(no description)");
        } catch (const ConfigError &e) {
            description = QStringLiteral("(unreadable: ") + e.message + QLatin1Char(')');
        }
        list.append({QFileInfo(file).completeBaseName(), description + suffix});
    }
    return list;
}

} // namespace

QList<QPair<QString, QString>> builtinPresets()
{
    return presetsIn(QStringLiteral(":/presets"), QString());
}

QList<QPair<QString, QString>> availablePresets()
{
    QList<QPair<QString, QString>> list = builtinPresets();
    QStringList names;
    for (const auto &p : list)
        names << p.first;
    for (const auto &p : presetsIn(userPresetFolder(), QStringLiteral(" [user preset]")))
        if (!names.contains(p.first)) // a built-in name wins (loadPreset takes the built-in)
            list.append(p);
    return list;
}

QJsonObject loadPreset(const QString &nameOrPath)
{
    QString path;
    const bool looksLikeFile =
        nameOrPath.endsWith(QLatin1String(".json")) || nameOrPath.contains(QLatin1Char('/'));
    if (looksLikeFile || QFileInfo::exists(nameOrPath)) {
        path = nameOrPath;
    } else {
        path = QStringLiteral(":/presets/") + nameOrPath + QStringLiteral(".json");
        if (!QFile::exists(path))
            path = userPresetFolder() + QLatin1Char('/') + nameOrPath + QStringLiteral(".json");
        if (!QFile::exists(path)) {
            QStringList names;
            for (const auto &p : availablePresets())
                names << p.first;
            fail(QStringLiteral("--preset ") + nameOrPath +
                 QStringLiteral(": no such preset (known: ") + names.join(QStringLiteral(", ")) +
                 QStringLiteral("; user presets go in ") + userPresetFolder() +
                 QStringLiteral("; or give a path to a .json file)"));
        }
    }
    QJsonObject obj;
    try {
        obj = readJsonObjectFile(path, QStringLiteral("preset file ") + printableName(path));
    } catch (const ConfigError &e) {
        fail(e.message);
    }

    if (!obj.contains(QStringLiteral("name")))
        obj.insert(QStringLiteral("name"), QFileInfo(path).completeBaseName());
    return obj;
}

QJsonValue valueAt(const QJsonObject &root, const QString &dottedKey)
{
    const QStringList parts = dottedKey.split(QLatin1Char('.'));
    QJsonValue v = root;
    for (const QString &part : parts) {
        if (!v.isObject())
            return QJsonValue(QJsonValue::Undefined);
        v = v.toObject().value(part);
    }
    return v;
}

void setValueAt(QJsonObject &root, const QString &dottedKey, const QJsonValue &value)
{
    const int dot = dottedKey.indexOf(QLatin1Char('.'));
    if (dot < 0) {
        root.insert(dottedKey, value);
        return;
    }
    const QString head = dottedKey.left(dot);
    QJsonObject child = root.value(head).toObject();
    setValueAt(child, dottedKey.mid(dot + 1), value);
    root.insert(head, child);
}

void removeValueAt(QJsonObject &root, const QString &dottedKey)
{
    const int dot = dottedKey.indexOf(QLatin1Char('.'));
    if (dot < 0) {
        root.remove(dottedKey);
        return;
    }
    const QString head = dottedKey.left(dot);
    if (!root.value(head).isObject())
        return;
    QJsonObject child = root.value(head).toObject();
    removeValueAt(child, dottedKey.mid(dot + 1));
    root.insert(head, child);
}

const QStringList &requiredKeys()
{
    // Keys whose default is the paper's Section V example (or no limit at all): removing
    // one from a preset would silently run another plant's model or an unlimited input.
    static const QStringList keys = {
        QStringLiteral("controller.na"),    QStringLiteral("controller.nb"),
        QStringLiteral("controller.gamma"), QStringLiteral("controller.theta0"),
        QStringLiteral("controller.u_min"), QStringLiteral("controller.u_max"),
        QStringLiteral("plant.type"),       QStringLiteral("device.type"),
    };
    return keys;
}

namespace {

/// A number written with a decimal comma ("0,5") is refused in every locale: as JSON, [0,5]
/// is two numbers and 0,5 no number at all, whatever the user meant. Where the locale's
/// decimal separator is ',' (de_DE), digits on both sides of a comma without a space are
/// read as a decimal comma, in arrays too ("[1,0,-0,5]"), unless the value writes its
/// decimals with '.' ("[0.5,1.5]"); elsewhere only a bare "0,5".
void refuseDecimalComma(const QString &key, const QString &text)
{
    static const QRegularExpression bare(QStringLiteral("^\\s*[-+]?\\d+,\\d+\\s*$"));
    static const QRegularExpression inside(QStringLiteral("\\d,\\d"));
    const bool commaLocale = QLocale().decimalPoint() == QLatin1String(",");
    const bool found =
        bare.match(text).hasMatch() ||
        (commaLocale && !text.contains(QLatin1Char('.')) && inside.match(text).hasMatch());
    if (!found || text.trimmed().startsWith(QLatin1Char('"')))
        return;
    fail(QStringLiteral("--set ") + key + QLatin1Char('=') + elided(text) +
         QStringLiteral(": a decimal comma is not accepted (the locale ") + QLocale().name() +
         QStringLiteral(" writes one); write numbers with '.', e.g. 0.5, and separate the "
                        "elements of an array with ', ' (comma and space): [0.5, 1]"));
}

} // namespace

void applyOverride(QJsonObject &preset, const QString &assignment, QStringList *notes)
{
    const int eq = assignment.indexOf(QLatin1Char('='));
    if (eq <= 0)
        fail(QStringLiteral("--set ") + elided(assignment) +
             QStringLiteral(": expected KEY=VALUE"));
    const QString key = assignment.left(eq).trimmed();
    const QString text = assignment.mid(eq + 1);
    static const QRegularExpression keyPattern(QStringLiteral("^[a-z0-9_]+(\\.[a-z0-9_]+)+$"));
    if (!keyPattern.match(key).hasMatch())
        fail(QStringLiteral("--set ") + elided(assignment) + QStringLiteral(": '") + elided(key) +
             QStringLiteral("' is not a key of the form section.name"));
    if (!findSpec(key) && !key.startsWith(QLatin1String("device.")) &&
        !key.startsWith(QLatin1String("plant.")) &&
        !key.startsWith(QLatin1String("controller.excitation.")) &&
        !key.startsWith(QLatin1String("scenario.reference.")))
        fail(key + QStringLiteral(": unknown key (see `riasmc-tuner --help` and docs/presets.md)"));
    refuseDecimalComma(key, text);
    // VALUE is JSON if it parses as JSON, otherwise a bare string.
    QString error;
    const QJsonDocument doc = parseJson("[" + text.toUtf8() + "]", &error);
    if (error.startsWith(QLatin1String("duplicate key")))
        fail(QStringLiteral("--set ") + elided(assignment) + QStringLiteral(": ") +
             error.replace(QRegularExpression(QStringLiteral(" at line 1, column \\d+")),
                           QString()));
    QJsonValue value;
    if (!doc.isNull() && doc.array().size() == 1)
        value = doc.array().at(0);
    else
        value = text;
    if (value.isNull()) { // KEY=null removes the key: its default applies again (said)
        if (requiredKeys().contains(key))
            fail(QStringLiteral("--set ") + key + QStringLiteral("=null is refused: ") + key +
                 QStringLiteral(" cannot be removed (its default belongs to another plant or "
                                "sets no limit); give its value instead"));
        const QJsonValue old = valueAt(preset, key);
        if (notes)
            *notes << (old.isUndefined()
                           ? QStringLiteral("--set ") + key + QStringLiteral("=null: ") + key +
                                 QStringLiteral(" is not in the preset; nothing removed")
                           : QStringLiteral("--set ") + key + QStringLiteral("=null removed ") +
                                 key + QStringLiteral(" (it was ") + jsonText(old) +
                                 QStringLiteral("): its default applies"));
        removeValueAt(preset, key);
        return;
    }
    setValueAt(preset, key, value);
}

Reference buildReference(const QJsonObject &ref, const QString &prefix)
{
    const QString type = ref.value(QStringLiteral("type")).toString(QStringLiteral("paper-square"));
    if (type == QLatin1String("paper-square"))
        return Reference::paperSquare();
    if (type == QLatin1String("constant")) {
        const QJsonValue v = ref.value(QStringLiteral("value"));
        if (!v.isDouble())
            fail(prefix + QStringLiteral(".value = ") + jsonText(v) +
                 QStringLiteral(" is invalid: expected a number"));
        return Reference::constant(v.toDouble());
    }
    if (type == QLatin1String("steps")) {
        const QJsonValue v = ref.value(QStringLiteral("schedule"));
        std::vector<std::pair<double, double>> schedule;
        bool ok = v.isArray() && !v.toArray().isEmpty();
        for (const QJsonValue &e : v.toArray()) {
            const QJsonArray pair = e.toArray();
            if (pair.size() != 2 || !pair[0].isDouble() || !pair[1].isDouble() ||
                pair[0].toDouble() < 0)
                ok = false;
            else
                schedule.emplace_back(pair[0].toDouble(), pair[1].toDouble());
        }
        if (!ok)
            fail(prefix + QStringLiteral(".schedule = ") + jsonText(v) +
                 QStringLiteral(
                     " is invalid: expected a non-empty array of [time_s >= 0, value] pairs"));
        return Reference::steps(std::move(schedule));
    }
    fail(prefix + QStringLiteral(".type = ") + jsonText(QJsonValue(type)) +
         QStringLiteral(" is invalid: one of paper-square, constant, steps"));
}

namespace {

/// controller.weights (with the old controller.type values) into RiasmcParams: the weight
/// mode, and for "placed" the weights of eq. 18 solved once (app/weights.h).
void resolveWeights(RunConfig &c, const QJsonObject &ctrl)
{
    RiasmcParams &p = c.riasmc;
    QString implied = QStringLiteral("online");
    if (c.controllerType == QLatin1String("riasmc-fixed"))
        implied = QStringLiteral("fixed");
    else if (c.controllerType.startsWith(QLatin1String("riasmc-fixed-")))
        implied = QStringLiteral("placed");
    const QJsonValue given = ctrl.value(QStringLiteral("weights"));
    if (!given.isUndefined() && c.controllerType != QLatin1String("riasmc") &&
        c.controllerType.startsWith(QLatin1String("riasmc")) && given.toString() != implied)
        throw ConfigError{QStringLiteral("controller.weights = \"") + given.toString() +
                          QStringLiteral("\" contradicts controller.type = \"") + c.controllerType +
                          QStringLiteral("\" (which means weights \"") + implied +
                          QStringLiteral("\"): use controller.type = \"riasmc\" with "
                                         "controller.weights")};
    c.weights = given.isUndefined() ? implied : given.toString();
    const QJsonValue gammaValue = ctrl.value(QStringLiteral("placement_gamma"));
    QJsonValue radius = ctrl.value(QStringLiteral("placement_radius"));
    if (radius.isUndefined() && c.controllerType == QLatin1String("riasmc-fixed-model"))
        radius = kModelPlacementRadius;
    if (!gammaValue.isUndefined() && !radius.isUndefined())
        throw ConfigError{QStringLiteral(
            "controller.placement_gamma and controller.placement_radius are both set: give one "
            "of them (the radius builds the placement Gamma from the model)")};
    p.fixedWeights = c.weights != QLatin1String("online");
    if (c.weights != QLatin1String("placed"))
        return;
    Poly gamma = p.gamma;
    QString what =
        QStringLiteral("controller.gamma = ") + jsonText(ctrl.value(QStringLiteral("gamma")));
    if (!gammaValue.isUndefined()) {
        gamma = toPoly(gammaValue, QStringLiteral("controller.placement_gamma"));
        RiasmcParams probe = p;
        probe.gamma = gamma;
        if (auto error = validate(probe))
            throw ConfigError{QString::fromStdString(error->message("controller."))
                                  .replace(QStringLiteral("controller.gamma"),
                                           QStringLiteral("controller.placement_gamma"))};
        what = QStringLiteral("controller.placement_gamma = ") + jsonText(gammaValue);
    } else if (!radius.isUndefined()) {
        gamma = modelPlacementGamma(p, radius.toDouble());
        what = QStringLiteral("controller.placement_radius = ") + jsonText(radius);
    }
    const std::optional<PlacedWeights> w = placeWeights(p, gamma);
    if (!w)
        throw ConfigError{QStringLiteral("controller.weights = \"placed\": eq. 18 has no "
                                         "well-conditioned solution for controller.theta0 = ") +
                          jsonText(ctrl.value(QStringLiteral("theta0"))) + QStringLiteral(" and ") +
                          what};
    p.pFixed = w->p;
    p.qFixed = w->qPrime;
}

/// controller.excitation = {"steps": [[A, s], ..], "prbs": [[bias A, amplitude A, s, bit s],
/// ..], "seed": n}: the calibration experiment (core/sma_calibration.h), inside
/// [0, controller.u_max].
SmaExperiment readExcitation(const QJsonObject &ctrl, double uMax)
{
    const QJsonValue ev = ctrl.value(QStringLiteral("excitation"));
    if (!ev.isObject())
        fail(QStringLiteral("controller.excitation = ") + jsonText(ev) +
             QStringLiteral(" is invalid: controller.type = \"excitation\" needs an object "
                            "{\"steps\": [[A, s], ..], \"prbs\": [[bias, amplitude, s, bit_s], "
                            "..], \"seed\": n}"));
    const QJsonObject e = ev.toObject();
    for (auto it = e.begin(); it != e.end(); ++it)
        if (!QStringList{QStringLiteral("steps"), QStringLiteral("prbs"), QStringLiteral("seed")}
                 .contains(it.key()))
            fail(QStringLiteral("controller.excitation.") + it.key() +
                 QStringLiteral(": unknown key (valid: steps, prbs, seed)"));
    SmaExperiment x;
    x.steps.clear();
    x.prbs.clear();
    auto rows = [&](const QString &key, int width, const QString &shape) {
        std::vector<std::vector<double>> out;
        const QJsonValue v = e.value(key);
        if (v.isUndefined())
            return out;
        const QString bad = QStringLiteral("controller.excitation.") + key + QStringLiteral(" = ") +
                            jsonText(v) + QStringLiteral(" is invalid: expected ") + shape;
        if (!v.isArray())
            fail(bad);
        for (const QJsonValue &row : v.toArray()) {
            if (!row.isArray() || row.toArray().size() != width)
                fail(bad);
            std::vector<double> r;
            for (const QJsonValue &n : row.toArray()) {
                if (!n.isDouble())
                    fail(bad);
                r.push_back(n.toDouble());
            }
            out.push_back(r);
        }
        return out;
    };
    for (const auto &r :
         rows(QStringLiteral("steps"), 2, QStringLiteral("[[current A, duration s], ..]")))
        x.steps.push_back({r[0], r[1]});
    for (const auto &r : rows(QStringLiteral("prbs"), 4,
                              QStringLiteral("[[bias A, amplitude A, duration s, bit s], ..]")))
        x.prbs.push_back({r[0], r[1], r[2], r[3]});
    const QJsonValue seed = e.value(QStringLiteral("seed"));
    if (!seed.isUndefined()) {
        if (!seed.isDouble() || seed.toDouble() < 0 ||
            std::floor(seed.toDouble()) != seed.toDouble())
            fail(QStringLiteral("controller.excitation.seed = ") + jsonText(seed) +
                 QStringLiteral(" is invalid: expected an integer >= 0"));
        x.seed = static_cast<std::uint64_t>(seed.toDouble());
    }
    if (auto error = x.validate(uMax))
        fail(QString::fromStdString(*error));
    return x;
}

} // namespace

RunConfig buildRunConfig(const QJsonObject &preset)
{
    // 1. Every key known, every value of its kind.
    QStringList keys;
    collectKeys(preset, QString(), keys);
    for (const QString &key : keys) {
        if (key.startsWith(QLatin1String("device.")) && key != QLatin1String("device.type"))
            continue; // validated against the backend's schema
        if (key.startsWith(QLatin1String("scenario.reference.")))
            continue; // validated by buildReference
        if (key.startsWith(QLatin1String("plant.")))
            continue; // validated by the plant factory below
        if (key.startsWith(QLatin1String("controller.excitation.")))
            continue; // validated by readExcitation below
        if (key.startsWith(QLatin1String("calibration.")))
            continue; // what calibrate found (app/calibrate.h reads it)
        const KeySpec *spec = findSpec(key);
        if (!spec)
            fail(key + QStringLiteral(": unknown key (see docs/presets.md)"));
        const QJsonValue v = valueAt(preset, key);
        if (!spec->kind.accepts(v))
            fail(key + QStringLiteral(" = ") + jsonText(v) +
                 QStringLiteral(" is invalid: expected ") + QLatin1String(spec->kind.expected));
        if (spec->check)
            if (auto what = spec->check(v))
                fail(key + QStringLiteral(" = ") + jsonText(v) +
                     QStringLiteral(" is invalid: expected ") + *what);
    }

    RunConfig c;
    c.json = preset;
    c.presetName = preset.value(QStringLiteral("name")).toString();
    c.presetDescription = preset.value(QStringLiteral("description")).toString();

    // 2. Controller.
    const QJsonObject ctrl = preset.value(QStringLiteral("controller")).toObject();
    c.controllerJson = ctrl;
    c.controllerType = ctrl.value(QStringLiteral("type")).toString(QStringLiteral("riasmc"));
    RiasmcParams &p = c.riasmc;
    {
        // The weight mode as the table's row sees it: placed weights run as fixed ones
        // (resolveWeights below solves them), and so do the old controller.type values.
        QJsonObject rows = ctrl;
        const QString weights = ctrl.value(QStringLiteral("weights")).toString();
        if (weights == QLatin1String("placed") ||
            (!ctrl.contains(QStringLiteral("weights")) &&
             c.controllerType.startsWith(QLatin1String("riasmc-fixed"))))
            rows[QStringLiteral("weights")] = QStringLiteral("fixed");
        const ParamTableOf<RiasmcParams> &table = riasmcParamTable();
        p = table.toParams(readParams(table, rows, table.values(p)), p);
    }
    if (auto error = validate(p))
        fail(QString::fromStdString(error->message("controller.")));
    resolveWeights(c, ctrl);
    {
        c.pid = pidParamTable().toParams(
            readParams(pidParamTable(), ctrl, pidParamTable().values(c.pid)), c.pid);
        c.flc = flcParamTable().toParams(
            readParams(flcParamTable(), ctrl, flcParamTable().values(c.flc)), c.flc);
    }

    // 3. Plant: read once into the typed configuration. The sim backend builds it, so a
    // refusal there refuses the run; a hardware run uses it for the SMA baselines' nominal
    // model only, and an unreadable section is said, not fatal.
    const QJsonObject plant = preset.value(QStringLiteral("plant")).toObject();
    c.plantJson = plant;
    c.plantType = plant.value(QStringLiteral("type")).toString(QStringLiteral("paper-section5"));
    c.seed = static_cast<quint64>(plant.value(QStringLiteral("seed")).toDouble(1));
    const QString deviceTypeForPlant = preset.value(QStringLiteral("device"))
                                           .toObject()
                                           .value(QStringLiteral("type"))
                                           .toString(QStringLiteral("sim"));
    {
        QString error;
        QStringList notices;
        const std::optional<PlantConfig> typed = readPlantSection(plant, &error, &notices);
        if (typed)
            c.plant = *typed;
        if (deviceTypeForPlant == QLatin1String("sim")) {
            if (!typed)
                fail(error);
            c.warnings << notices;
        } else if (!typed && c.plantType == QLatin1String("sma")) {
            c.warnings << error + QStringLiteral(" (the baselines' nominal model takes the "
                                                 "default SMA parameters)");
        }
    }

    if (c.plantType == QLatin1String("sma")) {
        // The FLC's nominal model is the simulated rig's, at the nominal 500 g load and
        // nominal convection, without the scenario's events: it degrades under load changes
        // and model mismatch, as in the paper.
        SmaParams nominal = c.plant.type == PlantConfig::Type::Sma ? c.plant.sma : SmaParams();
        nominal.loadKg = 0.5;
        nominal.loadEvents.clear();
        nominal.forcePulses.clear();
        nominal.lateral = SmaLateralDisturbance{};
        c.flc.nominal = nominal;
        c.pid.samplePeriod = nominal.samplePeriod;
    }
    if (c.controllerType == QLatin1String("pid")) {
        if (auto error = validatePidParams(c.pid))
            fail(QStringLiteral("controller.") + QString::fromStdString(*error));
    }
    if (c.controllerType == QLatin1String("flc")) {
        if (auto error = validateFlcParams(c.flc))
            fail(QStringLiteral("controller.") + QString::fromStdString(*error));
    }

    if (c.controllerType == QLatin1String("excitation"))
        c.excitation = readExcitation(ctrl, c.riasmc.uMax);

    // 4. Scenario.
    const QJsonObject scenario = preset.value(QStringLiteral("scenario")).toObject();
    c.scenarioJson = scenario;
    if (scenario.contains(QStringLiteral("steps")) &&
        scenario.contains(QStringLiteral("duration_s")))
        fail(QStringLiteral(
            "scenario.steps and scenario.duration_s are both set: give one of them"));
    c.steps = static_cast<long>(scenario.value(QStringLiteral("steps")).toDouble(200));
    c.durationS = scenario.value(QStringLiteral("duration_s")).toDouble(0.0);
    c.metricsFromS = scenario.value(QStringLiteral("metrics_from_s")).toDouble(0.0);
    c.referenceJson = scenario.value(QStringLiteral("reference")).toObject();
    buildReference(c.referenceJson, QStringLiteral("scenario.reference")); // validates

    // 5. Safety layer of the engine.
    const QJsonObject safety = preset.value(QStringLiteral("safety")).toObject();
    c.slewRate = safety.value(QStringLiteral("slew_rate")).toDouble(0.0);
    c.watchdogCycles = safety.value(QStringLiteral("watchdog_cycles")).toInt(c.watchdogCycles);

    // 6. Device.
    const QJsonObject device = preset.value(QStringLiteral("device")).toObject();
    c.deviceType = device.value(QStringLiteral("type")).toString(QStringLiteral("sim"));
    for (auto it = device.begin(); it != device.end(); ++it) {
        if (it.key() == QLatin1String("type"))
            continue;
        const QJsonValue v = it.value();
        dev::SettingValue sv;
        if (v.isBool())
            sv = v.toBool();
        else if (v.isDouble() && std::floor(v.toDouble()) == v.toDouble() &&
                 std::abs(v.toDouble()) < 9e15)
            sv = static_cast<long long>(v.toDouble());
        else if (v.isDouble())
            sv = v.toDouble();
        else if (v.isString())
            sv = v.toString().toStdString();
        else
            fail(QStringLiteral("device.") + it.key() + QStringLiteral(" = ") + jsonText(v) +
                 QStringLiteral(" is invalid: expected a number, a string or true/false"));
        c.deviceSettings[it.key().toStdString()] = sv;
    }
    return c;
}

QStringList experimentPlantKeys()
{
    return {QStringLiteral("load_events"), QStringLiteral("force_pulses"),
            QStringLiteral("lateral")};
}

QJsonObject experimentOf(const QJsonObject &preset)
{
    const QJsonObject plant = preset.value(QStringLiteral("plant")).toObject();
    QJsonObject events;
    for (const QString &k : experimentPlantKeys())
        if (plant.contains(k))
            events.insert(k, plant.value(k));
    QJsonObject e;
    e.insert(QStringLiteral("scenario"), preset.value(QStringLiteral("scenario")).toObject());
    e.insert(QStringLiteral("plant"), events);
    return e;
}

QJsonObject withExperiment(QJsonObject preset, const QJsonObject &experiment)
{
    preset.insert(QStringLiteral("scenario"),
                  experiment.value(QStringLiteral("scenario")).toObject());
    QJsonObject plant = preset.value(QStringLiteral("plant")).toObject();
    const QJsonObject events = experiment.value(QStringLiteral("plant")).toObject();
    for (const QString &k : experimentPlantKeys()) {
        if (events.contains(k))
            plant.insert(k, events.value(k));
        else
            plant.remove(k);
    }
    preset.insert(QStringLiteral("plant"), plant);
    return preset;
}

QStringList flattenedParameters(const QJsonObject &preset)
{
    QStringList keys;
    collectKeys(preset, QString(), keys);
    keys.sort();
    QStringList lines;
    for (const QString &key : keys)
        lines << key + QStringLiteral(" = ") + jsonText(valueAt(preset, key));
    return lines;
}

} // namespace riasmc::app
