#pragma once
// The automatic tuner (riasmc-tuner tune; docs/tuning-guide.md).
//
// A candidate is a point of a TuneSpace. It is scored on every scenario (a preset) times K
// plant variations; per scenario its RMSE over the metrics window and its TV(u) per second
// count by their worst case over the variations (or a quantile, --robust 0.9). The two
// objectives are relative to the paper's online settings (the scenario's preset with
// controller.type riasmc and online weights) on the nominal plant, taken over the scenarios
// by their maximum:
//
//   accuracy   = max over scenarios of RMSE / RMSE(paper, online)      (1 = as accurate)
//   smoothness = max over scenarios of TV(u)/s / TV(u)/s(paper, online) (0.1 = ten times less)
//
// A candidate is infeasible if it is refused, a run fails, a value is non-finite, or a
// set-point scenario does not settle. The plant varies in a box: its seed, the load (± 10 %),
// the convection coefficient h (± 20 %) and the sensor noise (× 1 .. 2). Variation 0 of the
// search is the nominal plant, variations 1 .. 8 the box's corners (load, h and noise at their
// extremes, each with a seed of its own), later ones random draws from the tune seed; the
// re-scoring of the pick draws its variations at random in the same box from another stream,
// never seen by the search.
//
// Bounds (--max-accuracy A, --max-smoothness S): a feasible candidate above either bound ranks
// behind every candidate within them (by how far it is outside, in log ratio), and the pick is
// made on the front of the candidates within the bounds (when there are any).
//
// Methods: nsga2 (pagmo2's NSGA-II, generation by generation), cmaes (pagmo2's CMA-ES on the
// scalar log(accuracy) + 0.25 log(smoothness), generation by generation), moead (pagmo2's
// MOEA/D-DE, one candidate after the other: in process only) and lhs (a Latin hypercube of
// --budget points). Every method is a deterministic function of the settings and of the
// evaluations done so far, so the work can be cut into plans: a plan holds the settings, the
// evaluations done and the batch to do next (one generation); shards of a batch run anywhere;
// the merge replays the method with the results and writes the next plan. The rows of a
// merged run equal those of a one-process run.
//
// Threading: the driver on one thread; evaluations on --jobs worker threads.

#include "app/tune_space.h"

#include <QJsonObject>
#include <QString>
#include <QStringList>
#include <atomic>
#include <functional>
#include <vector>

namespace riasmc::app {

/// Upper bounds on the objectives (0: none).
struct TuneBounds
{
    double accuracy = 0.0, smoothness = 0.0;
    bool any() const { return accuracy > 0.0 || smoothness > 0.0; }
    /// How far (accuracy, smoothness) lies outside the bounds: the sum of the log ratios above
    /// them; 0 within.
    double violation(double accuracy, double smoothness) const;
};

/// The box the plant varies in, as factors on the preset's values: centre ± half.
struct VariationBox
{
    struct Range
    {
        double centre, half;
    };
    Range load{1.0, 0.1};       ///< plant.load_kg (± 10 %)
    Range convection{1.0, 0.2}; ///< plant.convection, h (± 20 %)
    Range noise{1.5, 0.5};      ///< plant.noise_std (× 1 .. 2)
    bool operator==(const VariationBox &o) const;
    /// "load=0.9:1.1,h=0.8:1.2,noise=1:2"
    QString toString() const;
    /// Reads toString()'s form (any subset of the three, in any order).
    /// @throws ConfigError naming the part that is wrong and what is valid.
    static VariationBox parse(const QString &text);
};

struct TuneSettings
{
    QStringList scenarioNames;
    std::vector<QJsonObject> scenarios; ///< the presets, --set applied
    TuneSpace space;
    int budget = 200;    ///< candidates evaluated
    int variations = 3;  ///< plant variations per scenario in the search (the training set)
    int rescore = 0;     ///< validation variations (0: max(variations, 4))
    double quantile = 1; ///< 1: the worst case counts; else this quantile over the variations
    /// K: plant seeds per variation (--seeds K), the same for every candidate (common random
    /// numbers); what counts over them: seedQuantile < 0 the mean, else that quantile.
    int seeds = 1;
    double seedQuantile = -1.0;
    /// The test set (--test-seed, --test-seeds): testSeeds seeds drawn from testSeed, each on
    /// the nominal plant and the 8 corners of the variation box; 0 seeds: no test set.
    quint64 testSeed = 1;
    int testSeeds = 30;
    VariationBox box; ///< --box: where the training and validation variations lie
    QString pick = QStringLiteral("knee"); ///< knee | accuracy | smooth
    QString method = QStringLiteral("nsga2");
    quint64 seed = 1;
    int population = 0;          ///< nsga2: 0 picks one from the budget
    bool requireSettling = true; ///< set-point scenarios must settle (--allow-unsettled: no)
    TuneBounds bounds;           ///< --max-accuracy, --max-smoothness

    QJsonObject toJson() const;
    /// @throws ConfigError for a bad value.
    static TuneSettings fromJson(const QJsonObject &json);
    /// Checks every option and that every scenario accepts the space's corners.
    /// @throws ConfigError naming what is wrong.
    void validate() const;
    int populationSize() const;
};

/// The names of the methods.
QStringList tuneMethods();
/// Whether a method's batches can go to plans and shards (moead: one candidate at a time, no).
bool methodTakesPlans(const QString &method);

struct Variation
{
    int index = 0;     ///< the plant condition (its replicates share it)
    int replicate = 0; ///< which of the K seeds of the condition
    quint64 seed = 1;
    double load = 1.0, convection = 1.0, noise = 1.0; ///< scale factors
    QStringList extra; ///< absolute plant overrides (the wide-change set)
    /// The overrides on a preset's plant section.
    QStringList overrides(const QJsonObject &preset) const;
};

/// A scenario's preset with the paper's online settings, the objectives' reference for every
/// controller: controller.type riasmc with online weights, the rest of the preset as it is.
QJsonObject paperOnline(const QJsonObject &preset);
/// The search's variations (stream 0, the training set: variation 0 is the nominal plant) or
/// the validation set's (stream 1), each with its K seeds (settings.seeds; replicate j > 0 has
/// the seed of replicate 0 plus j 10^7).
std::vector<Variation> variations(const TuneSettings &settings, int stream, int count);
/// The test set: settings.testSeeds seeds drawn from settings.testSeed (>= 10^10: disjoint
/// from the training and validation seeds), each on the nominal plant and the 8 corners of the
/// box (index 0 .. 8; replicate: the seed's number).
std::vector<Variation> testVariations(const TuneSettings &settings);
/// The wide-change test set, beyond the box (where a fixed model must lose): 6 conditions
/// (load 0.7 kg, 1.0 kg, h 30, h 60, a 0.45 m wire, the load stepping 0.5 -> 0.7 -> 1.0 kg)
/// on the first min(testSeeds, kWideChangeSeeds) test seeds, nominal noise.
constexpr int kWideChangeSeeds = 10;
std::vector<Variation> wideChangeVariations(const TuneSettings &settings);
QStringList wideChangeNames();

struct ScenarioScore
{
    double rmse = 0.0, tvPerS = 0.0; ///< aggregated over the variations
    double rmseMedian = 0.0, tvMedian = 0.0;
};

/// One run of a candidate (a scenario on one plant variation and seed).
struct RunScore
{
    bool ok = false;
    double rmse = 0.0, tvPerS = 0.0;
    double thetaTravel = 0.0, updateShare = 0.0; ///< Evaluation's adaptation figures
};

struct TuneRow
{
    long id = 0;
    int generation = 0;
    std::vector<double> x;
    QJsonObject params;
    std::vector<ScenarioScore> scores;
    double accuracy = 0.0, smoothness = 0.0;
    bool feasible = false;
    QString note;
    /// Every run, by scenario then variation (in the order of the variations evaluated; not in
    /// evaluations.csv): the paired statistics of the report.
    std::vector<std::vector<RunScore>> runs;
};

/// The paper's settings on each scenario, nominal plant: the normalisers of the objectives.
struct References
{
    std::vector<double> rmse, tvPerS;
};

class TuneRunner
{
public:
    explicit TuneRunner(TuneSettings settings);
    const TuneSettings &settings() const { return m_settings; }

    /// The paper's online settings on the nominal plants (computed once, on first use).
    const References &references();
    /// One candidate over scenarios x variations (jobs threads); stop ends it early (empty
    /// optional-like: feasible false, note "interrupted").
    std::vector<TuneRow> evaluate(const std::vector<std::vector<double>> &points,
                                  const std::vector<long> &ids, int generation,
                                  const std::vector<Variation> &vars, int jobs,
                                  std::atomic<bool> *stop,
                                  const std::function<void(int done)> &progress = {});
    /// A preset (scenario i) scored like a candidate: the paper's settings for the plot.
    TuneRow evaluatePreset(const std::vector<QJsonObject> &presets,
                           const std::vector<Variation> &vars, int jobs);
    /// The overrides of a candidate's parameters.
    QStringList overrides(const QJsonObject &params) const;

private:
    TuneSettings m_settings;
    References m_refs;
    bool m_haveRefs = false;
};

/// The result of driving a method over the evaluations known so far.
struct DriveResult
{
    std::vector<TuneRow> rows;             ///< every evaluation, by id
    std::vector<std::vector<double>> todo; ///< the next batch (plans), with its ids
    std::vector<long> todoIds;
    int generation = 0; ///< of the next batch
    long proposed = 0;  ///< candidates the method proposed, repeats included (run once each)
    bool complete = false;
    bool interrupted = false;
};

/// Replays the method over `known`; evaluates what is missing when jobs > 0 (in process), else
/// stops at the first missing batch (plans). progress: after each batch, every row so far;
/// evaluated: within a batch, candidates done of the batch's size (for a progress bar).
DriveResult driveTune(TuneRunner &runner, const std::vector<TuneRow> &known, int jobs,
                      std::atomic<bool> *stop,
                      const std::function<void(const std::vector<TuneRow> &rows)> &progress = {},
                      const std::function<void(int done, int batch)> &evaluated = {});

/// Indices of the rows on the Pareto front (feasible, non-dominated), by accuracy.
std::vector<int> paretoFront(const std::vector<TuneRow> &rows);
/// The pick among the rows (knee | accuracy | smooth); -1 when nothing is feasible. With
/// bounds, among the rows within them when there are any (else among all).
int pickRow(const std::vector<TuneRow> &rows, const QString &pick, const TuneBounds &bounds = {});

/// evaluations.csv: a header and one line per row (every parameter and metric).
QString evaluationsHeader(const TuneSettings &settings);
QString evaluationsLine(const TuneSettings &settings, const TuneRow &row);
/// Reads lines written by evaluationsLine (id, generation, x, objectives, feasibility kept;
/// the parameters decoded again). @throws ConfigError naming the file and line.
std::vector<TuneRow> readEvaluations(const TuneSettings &settings, const QString &text,
                                     const QString &what);

/// The preset of a picked row: scenario 0 with the row's parameters.
QJsonObject bestPreset(const TuneRunner &runner, const TuneRow &row);

struct TuneOutputs
{
    QString bestPath, reportDir;
    bool interrupted = false;
    long proposed = 0; ///< DriveResult::proposed (0: not known); the report names the repeats
};
/// Picks, re-scores on unseen variations and writes BEST.json, DIR/report.md,
/// DIR/pareto.png, DIR/evaluations.csv. False with *error on an I/O failure.
bool writeTuneOutputs(TuneRunner &runner, const std::vector<TuneRow> &rows, int jobs,
                      const TuneOutputs &outputs, QString *summary, QString *error);

/// The pick and its headline as the report makes them (for the Tuning tab): the pick on the
/// validation set, its scores there, and the test set's median ratio with its 95 % interval,
/// p90 and worst per scenario. stop ends it early (the training set's pick then stands).
struct TuneHeadline
{
    int pick = -1;      ///< index into rows
    QString edge;       ///< "at the edge (...): widen the space", or empty
    QString validation; ///< "validation set (9 variations): accuracy 1.02, smoothness 0.07"
    QString testSet;    ///< "test set (30 seeds × 9 plants, ...)", empty: none
    QStringList test;   ///< one line per scenario
};
TuneHeadline tuneHeadline(TuneRunner &runner, const std::vector<TuneRow> &rows, int jobs,
                          std::atomic<bool> *stop = nullptr);

/// Renders the accuracy-smoothness scatter (log axes): every feasible evaluation, the front,
/// the marked points (name, accuracy, smoothness) and the pick.
struct MarkedPoint
{
    QString name;
    double accuracy, smoothness;
};
/// quantile: what counts over the variations (1: the worst case), named in the title.
bool renderPareto(const std::vector<TuneRow> &rows, const std::vector<MarkedPoint> &marks, int pick,
                  const QString &path, QString *error, const TuneBounds &bounds = {},
                  double quantile = 1.0);

/// A search's elapsed time or ETA as the progress shows it: "42 s", "7 min"; "?" if unknown.
QString durationText(double seconds);

} // namespace riasmc::app
