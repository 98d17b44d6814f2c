#include "app/tune_space.h"

#include "app/run_config.h"
#include "core/diophantine.h"
#include "core/poly.h"

#include <QJsonArray>
#include <algorithm>
#include <cmath>

namespace riasmc::app {

namespace {

[[noreturn]] void refuse(const QString &key, const QJsonValue &v, const QString &valid)
{
    throw ConfigError{QStringLiteral("space: ") + key + QStringLiteral(" = ") + jsonText(v) +
                      QStringLiteral(" is invalid: ") + valid};
}

QString num(double v)
{
    return QString::number(v, 'g', 17);
}

/// Bounds a parameter allows: lo/hi and whether they are open.
struct Allowed
{
    double lo, hi;
    bool loOpen, hiOpen;
    QString text;
};

bool inside(double v, const Allowed &a)
{
    return std::isfinite(v) && (a.loOpen ? v > a.lo : v >= a.lo) &&
           (a.hiOpen ? v < a.hi : v <= a.hi);
}

const double kInf = 1e300;
const Allowed kEpsilon{0.0, 2.0, true, false, QStringLiteral("0 < epsilon <= 2 (Lemma 1)")};
const Allowed kChiBar{1.0, kInf, true, false, QStringLiteral("chi_bar > 1 (eq. 21)")};
const Allowed kRealPole{-1.0, 1.0, true, true,
                        QStringLiteral("a real pole in (-1, 1) (a stable Gamma)")};
const Allowed kRadius{0.0, 1.0, false, true,
                      QStringLiteral("a pole radius in [0, 1) (a stable Gamma)")};
const Allowed kAngle{0.0, M_PI, false, false, QStringLiteral("an angle in [0, pi] rad")};
const Allowed kRate{0.0, kInf, true, false, QStringLiteral("a pole > 0 rad/s")};
const Allowed kGain{0.0, kInf, false, false, QStringLiteral("a gain >= 0")};
const Allowed kBias{0.0, 0.4, false, false, QStringLiteral("a bias in [0, 0.4] A")};

/// Reads a range ([lo, hi] or {"range": [lo, hi], "log": b}) or a fixed number.
/// Returns false (and sets *fixed) for a fixed number.
bool readRange(const QString &key, const QJsonValue &v, const Allowed &allowed, SpaceDim &dim,
               double *fixed)
{
    QJsonArray range;
    bool log = false;
    if (v.isDouble()) {
        if (!inside(v.toDouble(), allowed))
            refuse(key, v, QStringLiteral("expected ") + allowed.text);
        *fixed = v.toDouble();
        return false;
    }
    if (v.isArray()) {
        range = v.toArray();
    } else if (v.isObject()) {
        const QJsonObject o = v.toObject();
        for (auto it = o.begin(); it != o.end(); ++it)
            if (it.key() != QLatin1String("range") && it.key() != QLatin1String("log"))
                refuse(key, v,
                       QStringLiteral("unknown key '") + it.key() +
                           QStringLiteral("' (a range is [lo, hi] or {\"range\": [lo, "
                                          "hi], \"log\": true})"));
        range = o.value(QStringLiteral("range")).toArray();
        log = o.value(QStringLiteral("log")).toBool(false);
    } else {
        refuse(key, v, QStringLiteral("expected a range [lo, hi] or a number"));
    }
    if (range.size() != 2 || !range[0].isDouble() || !range[1].isDouble())
        refuse(key, v, QStringLiteral("expected a range [lo, hi] of two numbers"));
    const double lo = range[0].toDouble(), hi = range[1].toDouble();
    if (!(lo < hi))
        refuse(
            key, v,
            QStringLiteral("the range is empty (lo must be below hi; a number fixes the value)"));
    if (!inside(lo, allowed) || !inside(hi, allowed))
        refuse(key, v, QStringLiteral("the range must lie within ") + allowed.text);
    if (log && !(lo > 0.0))
        refuse(key, v, QStringLiteral("a log range needs lo > 0"));
    dim.key = key;
    dim.lo = lo;
    dim.hi = hi;
    dim.log = log;
    return true;
}

QJsonValue rangeJson(double lo, double hi, bool log = false)
{
    const QJsonArray r{lo, hi};
    if (!log)
        return r;
    return QJsonObject{{QStringLiteral("range"), r}, {QStringLiteral("log"), true}};
}

/// The default spaces (docs/tuning-guide.md explains the choices).
QJsonObject defaultJson(const QString &family)
{
    if (family == QLatin1String("riasmc"))
        return QJsonObject{{QStringLiteral("controller"), family},
                           {QStringLiteral("epsilon"), rangeJson(0.005, 2.0, true)},
                           {QStringLiteral("chi_bar"), rangeJson(1.005, 10.0, true)},
                           {QStringLiteral("weights"),
                            QJsonArray{QStringLiteral("online"), QStringLiteral("placed")}},
                           {QStringLiteral("gamma"),
                            QJsonObject{{QStringLiteral("real"), QJsonArray{QJsonArray{-0.9, 0.9}}},
                                        {QStringLiteral("pairs"),
                                         QJsonArray{QJsonObject{
                                             {QStringLiteral("radius"), QJsonArray{0.85, 0.999}},
                                             {QStringLiteral("angle"), QJsonArray{0.0, 0.6}}}}}}},
                           {QStringLiteral("placement_radius"), rangeJson(0.95, 0.999)}};
    if (family == QLatin1String("flc"))
        return QJsonObject{{QStringLiteral("controller"), family},
                           {QStringLiteral("flc.poles"),
                            QJsonArray{rangeJson(0.3, 40.0, true), rangeJson(0.3, 40.0, true),
                                       rangeJson(0.3, 40.0, true)}},
                           {QStringLiteral("flc.observer_pole"), rangeJson(5.0, 200.0, true)},
                           {QStringLiteral("flc.reference_pole"), rangeJson(0.05, 10.0, true)}};
    if (family == QLatin1String("pid"))
        return QJsonObject{{QStringLiteral("controller"), family},
                           {QStringLiteral("pid.kp"), rangeJson(0.5, 3000.0, true)},
                           {QStringLiteral("pid.ki"), rangeJson(0.05, 3000.0, true)},
                           {QStringLiteral("pid.kd"), rangeJson(0.001, 100.0, true)}};
    throw ConfigError{QStringLiteral("space: controller = \"") + family +
                      QStringLiteral("\" is invalid: expected riasmc, flc or pid")};
}

double decode(const SpaceDim &d, double x)
{
    x = std::clamp(x, 0.0, 1.0);
    if (d.log)
        return std::exp(std::log(d.lo) + x * (std::log(d.hi) - std::log(d.lo)));
    return d.lo + x * (d.hi - d.lo);
}

} // namespace

QString controllerFamily(const QString &type)
{
    return type.startsWith(QLatin1String("riasmc")) ? QStringLiteral("riasmc") : type;
}

ModelOrder modelOrder(const QJsonObject &preset)
{
    const RiasmcParams defaults;
    return {valueAt(preset, QStringLiteral("controller.na")).toInt(defaults.na),
            valueAt(preset, QStringLiteral("controller.nb")).toInt(defaults.nb)};
}

int gammaPoleLimit(ModelOrder order)
{
    return std::clamp(sylvesterSize(order.na, order.nb) - 1, 1, 6);
}

int gammaPoleLimit(const std::vector<QJsonObject> &scenarios)
{
    int limit = 6;
    for (const QJsonObject &p : scenarios)
        limit = std::min(limit, gammaPoleLimit(modelOrder(p)));
    return limit;
}

TuneSpace defaultSpace(const QString &family, int maxGammaPoles)
{
    return parseSpace(QJsonObject{{QStringLiteral("controller"), family}}, family, maxGammaPoles);
}

TuneSpace parseSpace(const QJsonObject &given, const QString &presetFamily, int maxGammaPoles)
{
    const QString family =
        given.value(QStringLiteral("controller")).toString(controllerFamily(presetFamily));
    QJsonObject json = defaultJson(family); // refuses an unknown family
    if (family == QLatin1String("riasmc") && !given.contains(QStringLiteral("gamma")) &&
        maxGammaPoles < 3) {
        // A low model order: the slow pair alone (two poles), or one real pole.
        QJsonObject g = json.value(QStringLiteral("gamma")).toObject();
        if (maxGammaPoles >= 2)
            g.remove(QStringLiteral("real"));
        else
            g = QJsonObject{{QStringLiteral("real"), QJsonArray{QJsonArray{-0.9, 0.999}}}};
        json.insert(QStringLiteral("gamma"), g);
    }
    for (auto it = given.begin(); it != given.end(); ++it) {
        if (!json.contains(it.key()))
            throw ConfigError{QStringLiteral("space: unknown key '") + it.key() +
                              QStringLiteral("' for controller ") + family +
                              QStringLiteral(" (known: ") + json.keys().join(QStringLiteral(", ")) +
                              QLatin1Char(')')};
        json.insert(it.key(), it.value());
    }
    TuneSpace s;
    s.controller = family;
    // A range [lo, hi] becomes a dimension of the space, a number a fixed value.
    auto dimension = [&](const QString &key, const QJsonValue &value, const Allowed &allowed) {
        SpaceDim d;
        double fixed = 0.0;
        if (readRange(key, value, allowed, d, &fixed))
            s.dims.push_back(d);
        else
            s.fixed.insert(key, fixed);
    };
    auto scalar = [&](const QString &key, const Allowed &allowed) {
        dimension(key, json.value(key), allowed);
    };
    if (family == QLatin1String("riasmc")) {
        scalar(QStringLiteral("epsilon"), kEpsilon);
        scalar(QStringLiteral("chi_bar"), kChiBar);
        const QJsonValue w = json.value(QStringLiteral("weights"));
        QStringList choices;
        if (w.isString())
            choices << w.toString();
        else
            for (const QJsonValue &c : w.toArray())
                choices << c.toString();
        for (const QString &c : choices)
            if (c != QLatin1String("online") && c != QLatin1String("placed") &&
                c != QLatin1String("fixed"))
                refuse(QStringLiteral("weights"), w,
                       QStringLiteral("expected online, fixed or placed, or a list of them"));
        if (choices.isEmpty())
            refuse(QStringLiteral("weights"), w,
                   QStringLiteral("expected at least one weight mode"));
        if (choices.size() == 1) {
            s.fixed.insert(QStringLiteral("weights"), choices.front());
        } else {
            SpaceDim d;
            d.key = QStringLiteral("weights");
            d.choices = choices;
            s.dims.push_back(d);
        }
        const QJsonValue g = json.value(QStringLiteral("gamma"));
        const QJsonObject go = g.toObject();
        if (!g.isObject())
            refuse(QStringLiteral("gamma"), g,
                   QStringLiteral("expected {\"real\": [[lo, hi], ..], \"pairs\": [{\"radius\": "
                                  "[lo, hi], \"angle\": [lo, hi]}, ..]}"));
        for (auto it = go.begin(); it != go.end(); ++it)
            if (it.key() != QLatin1String("real") && it.key() != QLatin1String("pairs"))
                refuse(QStringLiteral("gamma"), g,
                       QStringLiteral("unknown key '") + it.key() +
                           QStringLiteral("' (real, pairs)"));
        const QJsonArray real = go.value(QStringLiteral("real")).toArray();
        const QJsonArray pairs = go.value(QStringLiteral("pairs")).toArray();
        if (real.size() + 2 * pairs.size() < 1 || real.size() + 2 * pairs.size() > 6)
            refuse(QStringLiteral("gamma"), g,
                   QStringLiteral("expected 1 to 6 poles (real ones and pairs)"));
        for (int i = 0; i < real.size(); ++i)
            dimension(QStringLiteral("gamma.real[%1]").arg(i), real[i], kRealPole);
        for (int i = 0; i < pairs.size(); ++i) {
            const QJsonObject p = pairs[i].toObject();
            const QString base = QStringLiteral("gamma.pair[%1]").arg(i);
            if (!pairs[i].isObject() || !p.contains(QStringLiteral("radius")) ||
                !p.contains(QStringLiteral("angle")) || p.size() != 2)
                refuse(base, pairs[i], QStringLiteral("expected {\"radius\": .., \"angle\": ..}"));
            for (const char *part : {"radius", "angle"})
                dimension(base + QLatin1Char('.') + QLatin1String(part),
                          p.value(QLatin1String(part)), part[0] == 'r' ? kRadius : kAngle);
        }
        s.gammaReal = static_cast<int>(real.size());
        s.gammaPairs = static_cast<int>(pairs.size());
        scalar(QStringLiteral("placement_radius"), kRadius);
    } else if (family == QLatin1String("flc")) {
        const QJsonArray poles = json.value(QStringLiteral("flc.poles")).toArray();
        if (poles.size() != 3)
            refuse(QStringLiteral("flc.poles"), json.value(QStringLiteral("flc.poles")),
                   QStringLiteral("expected three ranges (or numbers), one per pole"));
        for (int i = 0; i < 3; ++i)
            dimension(QStringLiteral("flc.poles[%1]").arg(i), poles[i], kRate);
        scalar(QStringLiteral("flc.observer_pole"), kRate);
        scalar(QStringLiteral("flc.reference_pole"), kRate);
    } else {
        scalar(QStringLiteral("pid.kp"), kGain);
        scalar(QStringLiteral("pid.ki"), kGain);
        scalar(QStringLiteral("pid.kd"), kGain);
        if (json.contains(QStringLiteral("pid.bias")))
            scalar(QStringLiteral("pid.bias"), kBias);
    }
    if (s.dims.empty())
        throw ConfigError{QStringLiteral("space: every parameter is fixed: nothing to tune")};
    return s;
}

QJsonObject TuneSpace::toJson() const
{
    QJsonObject o{{QStringLiteral("controller"), controller}};
    auto dimJson = [](const SpaceDim &d) -> QJsonValue {
        if (!d.choices.isEmpty())
            return QJsonArray::fromStringList(d.choices);
        return rangeJson(d.lo, d.hi, d.log);
    };
    auto value = [&](const QString &key) -> QJsonValue {
        for (const SpaceDim &d : dims)
            if (d.key == key)
                return dimJson(d);
        return fixed.value(key);
    };
    if (controller == QLatin1String("riasmc")) {
        for (const char *k : {"epsilon", "chi_bar", "weights", "placement_radius"})
            o.insert(QLatin1String(k), value(QLatin1String(k)));
        QJsonArray real, pairs;
        for (int i = 0; i < gammaReal; ++i)
            real.append(value(QStringLiteral("gamma.real[%1]").arg(i)));
        for (int i = 0; i < gammaPairs; ++i) {
            const QString b = QStringLiteral("gamma.pair[%1]").arg(i);
            pairs.append(
                QJsonObject{{QStringLiteral("radius"), value(b + QStringLiteral(".radius"))},
                            {QStringLiteral("angle"), value(b + QStringLiteral(".angle"))}});
        }
        o.insert(QStringLiteral("gamma"),
                 QJsonObject{{QStringLiteral("real"), real}, {QStringLiteral("pairs"), pairs}});
    } else if (controller == QLatin1String("flc")) {
        QJsonArray poles;
        for (int i = 0; i < 3; ++i)
            poles.append(value(QStringLiteral("flc.poles[%1]").arg(i)));
        o.insert(QStringLiteral("flc.poles"), poles);
        o.insert(QStringLiteral("flc.observer_pole"), value(QStringLiteral("flc.observer_pole")));
        o.insert(QStringLiteral("flc.reference_pole"), value(QStringLiteral("flc.reference_pole")));
    } else {
        for (const char *k : {"pid.kp", "pid.ki", "pid.kd", "pid.bias"}) {
            const QJsonValue v = value(QLatin1String(k));
            if (!v.isUndefined())
                o.insert(QLatin1String(k), v);
        }
    }
    return o;
}

QJsonObject decodePoint(const TuneSpace &space, const std::vector<double> &x)
{
    QJsonObject flat = space.fixed;
    for (std::size_t i = 0; i < space.dims.size() && i < x.size(); ++i) {
        const SpaceDim &d = space.dims[i];
        if (!d.choices.isEmpty()) {
            const int n = static_cast<int>(d.choices.size());
            const int k = std::clamp(static_cast<int>(std::floor(x[i] * n)), 0, n - 1);
            flat.insert(d.key, d.choices[k]);
        } else {
            flat.insert(d.key, decode(d, x[i]));
        }
    }
    QJsonObject out;
    if (space.controller == QLatin1String("riasmc")) {
        out.insert(QStringLiteral("epsilon"), flat.value(QStringLiteral("epsilon")));
        out.insert(QStringLiteral("chi_bar"), flat.value(QStringLiteral("chi_bar")));
        const QString weights = flat.value(QStringLiteral("weights")).toString();
        out.insert(QStringLiteral("weights"), weights);
        if (weights == QLatin1String("placed")) {
            out.insert(QStringLiteral("placement_radius"),
                       flat.value(QStringLiteral("placement_radius")));
        } else if (weights == QLatin1String("online")) {
            Poly g{1.0};
            QJsonArray poles;
            for (int i = 0; i < space.gammaReal; ++i) {
                const double p = flat.value(QStringLiteral("gamma.real[%1]").arg(i)).toDouble();
                g = g * Poly{1.0, -p};
                poles.append(p);
            }
            for (int i = 0; i < space.gammaPairs; ++i) {
                const QString b = QStringLiteral("gamma.pair[%1]").arg(i);
                const double r = flat.value(b + QStringLiteral(".radius")).toDouble();
                const double a = flat.value(b + QStringLiteral(".angle")).toDouble();
                g = g * Poly{1.0, -2.0 * r * std::cos(a), r * r};
                poles.append(
                    QJsonObject{{QStringLiteral("radius"), r}, {QStringLiteral("angle"), a}});
            }
            QJsonArray coeffs;
            for (int i = 0; i < g.size(); ++i)
                coeffs.append(g[i]);
            out.insert(QStringLiteral("gamma"), coeffs);
            out.insert(QStringLiteral("gamma_poles"), poles);
        }
    } else if (space.controller == QLatin1String("flc")) {
        QJsonArray poles;
        for (int i = 0; i < 3; ++i)
            poles.append(flat.value(QStringLiteral("flc.poles[%1]").arg(i)));
        out.insert(QStringLiteral("flc.poles"), poles);
        out.insert(QStringLiteral("flc.observer_pole"),
                   flat.value(QStringLiteral("flc.observer_pole")));
        out.insert(QStringLiteral("flc.reference_pole"),
                   flat.value(QStringLiteral("flc.reference_pole")));
    } else {
        for (const char *k : {"pid.kp", "pid.ki", "pid.kd", "pid.bias"})
            if (flat.contains(QLatin1String(k)))
                out.insert(QLatin1String(k), flat.value(QLatin1String(k)));
    }
    return out;
}

QStringList pointOverrides(const TuneSpace &space, const QJsonObject &p)
{
    auto text = [](const QJsonValue &v) -> QString {
        if (v.isDouble())
            return num(v.toDouble());
        if (v.isArray()) {
            QStringList parts;
            for (const QJsonValue &e : v.toArray())
                parts << num(e.toDouble());
            return QLatin1Char('[') + parts.join(QLatin1Char(',')) + QLatin1Char(']');
        }
        return v.toString();
    };
    QStringList o;
    if (space.controller == QLatin1String("riasmc")) {
        o << QStringLiteral("controller.type=riasmc")
          << QStringLiteral("controller.epsilon=") + text(p.value(QStringLiteral("epsilon")))
          << QStringLiteral("controller.chi_bar=") + text(p.value(QStringLiteral("chi_bar")))
          << QStringLiteral("controller.weights=") + text(p.value(QStringLiteral("weights")))
          << QStringLiteral("controller.placement_gamma=null");
        if (p.contains(QStringLiteral("gamma")))
            o << QStringLiteral("controller.gamma=") + text(p.value(QStringLiteral("gamma")));
        o << QStringLiteral("controller.placement_radius=") +
                 (p.contains(QStringLiteral("placement_radius"))
                      ? text(p.value(QStringLiteral("placement_radius")))
                      : QStringLiteral("null"));
    } else {
        o << QStringLiteral("controller.type=") + space.controller;
        for (auto it = p.begin(); it != p.end(); ++it)
            o << QStringLiteral("controller.") + it.key() + QLatin1Char('=') + text(it.value());
    }
    return o;
}

QStringList edgeDims(const TuneSpace &space, const std::vector<double> &x)
{
    QStringList out;
    for (std::size_t i = 0; i < space.dims.size() && i < x.size(); ++i) {
        const SpaceDim &d = space.dims[i];
        if (!d.choices.isEmpty())
            continue;
        if (x[i] <= 0.01)
            out << d.key + QStringLiteral(" at its lower bound ") + QString::number(d.lo, 'g', 4);
        else if (x[i] >= 0.99)
            out << d.key + QStringLiteral(" at its upper bound ") + QString::number(d.hi, 'g', 4);
    }
    return out;
}

} // namespace riasmc::app
