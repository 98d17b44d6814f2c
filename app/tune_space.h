#pragma once
// What the tuner searches: a box of controller parameters, decoded from the unit cube
// [0, 1]^d the optimiser works in. One default space per controller family; a SPACE.json
// overrides it key by key (docs/tuning-guide.md):
//
//   {
//     "controller": "riasmc",                     riasmc | flc | pid
//     "epsilon": [0.05, 2],                       a range [lo, hi] (linear) or
//     "chi_bar": {"range": [1.005, 3], "log": true},   with a log scale (lo > 0),
//     "weights": ["online", "placed"],            a list of choices, or one fixed value,
//     "gamma": {"real": [[-0.9, 0.9]],            Gamma by its poles: real poles in (-1, 1),
//               "pairs": [{"radius": [0.9, 0.999], "angle": [0, 0.4]}]},
//                                                 complex pairs r e^(+-j a), r < 1:
//                                                 every candidate Gamma is stable
//     "placement_radius": [0.95, 0.999]           the slow roots of a model-built Gamma
//   }                                             (weights placed, app/weights.h)
//
//   flc: "flc.poles": [[lo, hi], [lo, hi], [lo, hi]] rad/s, "flc.observer_pole",
//        "flc.reference_pole";  pid: "pid.kp", "pid.ki", "pid.kd", "pid.bias".
//
// A key the space does not name keeps its default range; a number (or one string) fixes it.
// Unknown keys, empty ranges (lo >= hi), ranges outside what the parameter allows (an
// unstable Gamma bound, epsilon > 2, a negative gain) are refused naming the key.
//
// Threading: any thread (values).

#include <QJsonObject>
#include <QString>
#include <QStringList>
#include <vector>

namespace riasmc::app {

struct SpaceDim
{
    QString key; ///< "epsilon", "gamma.real[0]", "gamma.pair[0].radius", "pid.kp", ...
    double lo = 0.0, hi = 1.0;
    bool log = false;
    QStringList choices; ///< non-empty: a choice (x in [0, 1) picks one)
};

struct TuneSpace
{
    QString controller = QStringLiteral("riasmc"); ///< riasmc | flc | pid
    std::vector<SpaceDim> dims;
    QJsonObject fixed; ///< parameters fixed by the space ("weights": "placed", ...)
    int gammaReal = 0, gammaPairs = 0;
    /// The space as JSON (what a plan carries; parseSpace() reads it back).
    QJsonObject toJson() const;
};

/// The controller family of a preset's controller.type (riasmc-* -> riasmc).
QString controllerFamily(const QString &controllerType);

/// The model order of a preset's controller (RiasmcParams' na, nb where it gives none).
struct ModelOrder
{
    int na, nb;
};
ModelOrder modelOrder(const QJsonObject &preset);
/// The most poles of Gamma an order allows (deg Gamma is at most sylvesterSize(na, nb) - 1;
/// na = nb = 2 allows 3, na = 1 and nb <= 2 allows 2), and the most every scenario allows.
int gammaPoleLimit(ModelOrder order);
int gammaPoleLimit(const std::vector<QJsonObject> &scenarios);

/// The built-in space of a family. @throws ConfigError for an unknown family.
TuneSpace defaultSpace(const QString &family, int maxGammaPoles = 6);
/// A SPACE.json over the family's default space. Where the json gives no "gamma" and the
/// default's poles (one real, one pair) are more than maxGammaPoles, the default keeps the
/// pair only. @throws ConfigError naming the bad key.
TuneSpace parseSpace(const QJsonObject &json, const QString &presetFamily, int maxGammaPoles = 6);

/// The parameters of a point x in [0, 1]^d as a JSON object of the space's keys (gamma as
/// its coefficients), and the overrides that set them in a preset.
QJsonObject decodePoint(const TuneSpace &space, const std::vector<double> &x);
QStringList pointOverrides(const TuneSpace &space, const QJsonObject &decoded);

/// The dimensions where x lies on a bound of the space (within 1 % of its width; choices do
/// not count), as "flc.poles[0] at its upper bound 10": a pick there may be limited by the
/// space rather than the plant (the report says "at the edge: widen the space").
QStringList edgeDims(const TuneSpace &space, const std::vector<double> &x);

} // namespace riasmc::app
