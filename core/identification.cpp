#include "core/identification.h"

#include "core/csv_reader.h"
#include "core/poly.h"
#include "core/sample.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace riasmc {

namespace {

bool fail(std::string *error, const std::string &message)
{
    if (error)
        *error = message;
    return false;
}

constexpr double kSmallestIdentifiable = 1e-150;

std::string formatShort(double v)
{
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", v);
    return text;
}

bool checkData(const std::vector<double> &u, const std::vector<double> &y, int na, int nb,
               std::string *error)
{
    if (na < 1 || na > kMaxOrder)
        return fail(error, "na = " + std::to_string(na) + " is out of range: valid 1.." +
                               std::to_string(kMaxOrder));
    if (nb < 1 || nb > kMaxOrder)
        return fail(error, "nb = " + std::to_string(nb) + " is out of range: valid 1.." +
                               std::to_string(kMaxOrder));
    if (u.size() != y.size())
        return fail(error, "u has " + std::to_string(u.size()) + " samples but y has " +
                               std::to_string(y.size()) + ": they must match");
    const std::size_t n0 = static_cast<std::size_t>(std::max(na, nb));
    const std::size_t need = n0 + static_cast<std::size_t>(na + nb);
    if (u.size() < need)
        return fail(error, "the record has " + std::to_string(u.size()) + " samples: at least " +
                               std::to_string(need) + " are needed for na = " + std::to_string(na) +
                               ", nb = " + std::to_string(nb));
    double uMax = 0.0, yMax = 0.0;
    for (std::size_t k = 0; k < u.size(); ++k) {
        if (!std::isfinite(u[k]) || !std::isfinite(y[k]))
            return fail(error, "sample " + std::to_string(k) + " is not finite");
        uMax = std::max(uMax, std::abs(u[k]));
        yMax = std::max(yMax, std::abs(y[k]));
    }
    // Below about 1e-150 the products of the regression underflow: the estimate would be
    // 0 with a "perfect" fit. Say so instead (and how to fix it: other units).
    for (const auto &[name, largest] : {std::pair<const char *, double>{"u", uMax}, {"y", yMax}})
        if (!(largest >= kSmallestIdentifiable))
            return fail(error, std::string("every ") + name + " is " +
                                   (largest == 0.0 ? std::string("0")
                                                   : "below " + formatShort(kSmallestIdentifiable) +
                                                         " in magnitude (largest |" + name +
                                                         "| = " + formatShort(largest) + ")") +
                                   ": there is nothing to identify; check the column, or record "
                                   "it in other units");
    return true;
}

void regressor(const std::vector<double> &u, const std::vector<double> &y, int na, int nb,
               std::size_t k, double *phi)
{
    for (int i = 0; i < nb; ++i)
        phi[i] = u[k - 1 - static_cast<std::size_t>(i)];
    for (int i = 0; i < na; ++i)
        phi[nb + i] = -y[k - 1 - static_cast<std::size_t>(i)];
}

// Roots in z of c0 z^n + c1 z^(n-1) + .. + cn, largest modulus first.
std::vector<std::complex<double>> polyRoots(const std::vector<double> &c)
{
    std::vector<std::complex<double>> roots = polynomialRoots(c);
    std::sort(roots.begin(), roots.end(), [](const auto &a, const auto &b) {
        return std::abs(a) != std::abs(b) ? std::abs(a) > std::abs(b) : a.imag() > b.imag();
    });
    return roots;
}

} // namespace

bool identifyArxBatch(const std::vector<double> &u, const std::vector<double> &y, int na, int nb,
                      std::vector<double> &theta, std::string *error)
{
    if (!checkData(u, y, na, nb, error))
        return false;
    const std::size_t n0 = static_cast<std::size_t>(std::max(na, nb));
    const int n = na + nb;
    const Eigen::Index rows = static_cast<Eigen::Index>(u.size() - n0);
    Eigen::MatrixXd phi(rows, n);
    Eigen::VectorXd target(rows);
    double row[2 * kMaxOrder];
    for (std::size_t k = n0; k < u.size(); ++k) {
        regressor(u, y, na, nb, k, row);
        const Eigen::Index r = static_cast<Eigen::Index>(k - n0);
        for (int j = 0; j < n; ++j)
            phi(r, j) = row[j];
        target(r) = y[k];
    }
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(phi);
    qr.setThreshold(1e-10);
    if (qr.rank() < n)
        return fail(error, "the regressors are not persistently exciting: rank " +
                               std::to_string(qr.rank()) + " of " + std::to_string(n) +
                               " (a constant or too simple input?)");
    const Eigen::VectorXd solution = qr.solve(target);
    theta.assign(solution.data(), solution.data() + n);
    return true;
}

bool identifyArxRls(const std::vector<double> &u, const std::vector<double> &y, int na, int nb,
                    const RlsOptions &options, std::vector<double> &theta, std::string *error)
{
    if (!checkData(u, y, na, nb, error))
        return false;
    const int n = na + nb;
    if (!(std::isfinite(options.p0) && options.p0 > 0.0))
        return fail(error,
                    "rls.p0 = " + std::to_string(options.p0) + " is out of range: valid > 0");
    if (!(std::isfinite(options.forgetting) && options.forgetting > 0.0 &&
          options.forgetting <= 1.0))
        return fail(error, "rls.forgetting = " + std::to_string(options.forgetting) +
                               " is out of range: valid (0, 1]");
    if (!options.theta0.empty() && static_cast<int>(options.theta0.size()) != n)
        return fail(error, "rls.theta0 has " + std::to_string(options.theta0.size()) +
                               " values: valid nb + na = " + std::to_string(n));
    Eigen::VectorXd th = Eigen::VectorXd::Zero(n);
    for (std::size_t i = 0; i < options.theta0.size(); ++i)
        th(static_cast<Eigen::Index>(i)) = options.theta0[i];
    Eigen::MatrixXd p = options.p0 * Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd phi(n);
    double row[2 * kMaxOrder];
    const std::size_t n0 = static_cast<std::size_t>(std::max(na, nb));
    for (std::size_t k = n0; k < u.size(); ++k) {
        regressor(u, y, na, nb, k, row);
        for (int j = 0; j < n; ++j)
            phi(j) = row[j];
        const Eigen::VectorXd pPhi = p * phi;
        const double denom = options.forgetting + phi.dot(pPhi);
        th += pPhi * ((y[k] - phi.dot(th)) / denom);
        p = (p - pPhi * pPhi.transpose() / denom) / options.forgetting;
        p = 0.5 * (p + p.transpose()); // keep it symmetric against rounding
    }
    theta.assign(th.data(), th.data() + n);
    if (!std::all_of(theta.begin(), theta.end(), [](double v) { return std::isfinite(v); }))
        return fail(error, "RLS diverged (non-finite estimate)");
    return true;
}

bool evaluateArxFit(const std::vector<double> &u, const std::vector<double> &y, int na, int nb,
                    const std::vector<double> &theta, ArxFit &fit, std::string *error)
{
    if (!checkData(u, y, na, nb, error))
        return false;
    const int n = na + nb;
    if (static_cast<int>(theta.size()) != n)
        return fail(error, "theta has " + std::to_string(theta.size()) +
                               " values: valid nb + na = " + std::to_string(n));
    fit.na = na;
    fit.nb = nb;
    fit.theta = theta;
    const std::size_t n0 = static_cast<std::size_t>(std::max(na, nb));
    std::vector<double> sim(y.begin(), y.begin() + static_cast<std::ptrdiff_t>(n0));
    sim.resize(y.size());
    double row[2 * kMaxOrder];
    double sumPred = 0.0, sumSim = 0.0;
    for (std::size_t k = n0; k < y.size(); ++k) {
        regressor(u, y, na, nb, k, row);
        double pred = 0.0;
        for (int j = 0; j < n; ++j)
            pred += row[j] * theta[static_cast<std::size_t>(j)];
        regressor(u, sim, na, nb, k, row);
        double s = 0.0;
        for (int j = 0; j < n; ++j)
            s += row[j] * theta[static_cast<std::size_t>(j)];
        // A free-running unstable model may overflow; report it as infinite, not NaN.
        sim[k] = std::isfinite(s) ? s : std::copysign(HUGE_VAL, s);
        sumPred += (y[k] - pred) * (y[k] - pred);
        const double d = y[k] - sim[k];
        sumSim += std::isfinite(d) ? d * d : HUGE_VAL;
    }
    const double count = static_cast<double>(y.size() - n0);
    fit.samplesUsed = static_cast<int>(y.size() - n0);
    fit.predictionRmse = std::sqrt(sumPred / count);
    fit.simulationRmse = std::sqrt(sumSim / count);
    std::vector<double> a(1, 1.0);
    for (int i = 0; i < na; ++i)
        a.push_back(theta[static_cast<std::size_t>(nb + i)]);
    fit.poles = polyRoots(a);
    fit.zeros = polyRoots(std::vector<double>(theta.begin(), theta.begin() + nb));
    return true;
}

bool identifyArx(const std::vector<double> &u, const std::vector<double> &y,
                 const IdentificationOptions &options, IdentificationResult &result,
                 std::string *error)
{
    if (!checkData(u, y, options.na, options.nb, error))
        return false;
    std::vector<double> uc = u, yc = y;
    double uMean = 0.0, yMean = 0.0;
    if (options.removeMeans) {
        for (std::size_t k = 0; k < u.size(); ++k) {
            uMean += u[k];
            yMean += y[k];
        }
        uMean /= static_cast<double>(u.size());
        yMean /= static_cast<double>(y.size());
        for (std::size_t k = 0; k < u.size(); ++k) {
            uc[k] -= uMean;
            yc[k] -= yMean;
        }
    }
    std::vector<double> thetaRls, thetaBatch;
    if (!identifyArxRls(uc, yc, options.na, options.nb, options.rls, thetaRls, error))
        return false;
    if (!identifyArxBatch(uc, yc, options.na, options.nb, thetaBatch, error))
        return false;
    if (!evaluateArxFit(uc, yc, options.na, options.nb, thetaRls, result.rls, error) ||
        !evaluateArxFit(uc, yc, options.na, options.nb, thetaBatch, result.batch, error))
        return false;
    for (ArxFit *f : {&result.rls, &result.batch}) {
        f->meansRemoved = options.removeMeans;
        f->uMean = uMean;
        f->yMean = yMean;
    }
    return true;
}

std::vector<double> prbsSequence(int count, int switchSamples, std::uint64_t seed)
{
    std::vector<double> out;
    if (count <= 0)
        return out;
    switchSamples = std::max(1, switchSamples);
    // A dense start state (splitmix64 of the seed): from a sparse one (seed 1, 2, ..) a trinomial
    // LFSR emits long runs of one level for thousands of bits.
    std::uint64_t z = seed + 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    std::uint32_t state = static_cast<std::uint32_t>(z & 0x7FFFFFFFu);
    if (state == 0)
        state = 0x5EED1234u & 0x7FFFFFFFu;
    out.reserve(static_cast<std::size_t>(count));
    double level = 1.0;
    for (int k = 0; k < count; ++k) {
        if (k % switchSamples == 0) {
            // Fibonacci LFSR, taps 31 and 28: period 2^31 - 1.
            const std::uint32_t bit = ((state >> 30) ^ (state >> 27)) & 1u;
            state = ((state << 1) | bit) & 0x7FFFFFFFu;
            level = bit ? 1.0 : -1.0;
        }
        out.push_back(level);
    }
    return out;
}

bool exciteSmaPlant(const SmaParams &params, const SmaExcitation &ex, std::vector<double> &u,
                    std::vector<double> &y, std::string *error)
{
    if (auto err = validateSmaParams(params, nullptr))
        return fail(error, *err);
    auto bad = [&](const char *name, double v, const char *range) {
        std::ostringstream s;
        s << "excitation." << name << " = " << v << " is out of range: valid " << range;
        return fail(error, s.str());
    };
    if (!(std::isfinite(ex.bias) && ex.bias >= 0.0 && ex.bias <= params.maxCurrent))
        return bad("bias", ex.bias, "[0, max_current] A");
    if (!(std::isfinite(ex.amplitude) && ex.amplitude >= 0.0 && ex.amplitude <= ex.bias &&
          ex.bias + ex.amplitude <= params.maxCurrent))
        return bad("amplitude", ex.amplitude, "[0, bias] A with bias + amplitude <= max_current");
    if (!(std::isfinite(ex.warmUp) && ex.warmUp >= 0.0 && ex.warmUp <= 1e5))
        return bad("warm_up", ex.warmUp, "[0, 1e5] s");
    if (!(std::isfinite(ex.duration) && ex.duration > 0.0 && ex.duration <= 1e5))
        return bad("duration", ex.duration, "(0, 1e5] s");
    if (!(std::isfinite(ex.switchingPeriod) && ex.switchingPeriod >= params.samplePeriod &&
          ex.switchingPeriod <= ex.duration))
        return bad("switching_period", ex.switchingPeriod, "[sample_period, duration] s");

    SmaPlant plant(params);
    const double ts = params.samplePeriod;
    const long warm = std::lround(ex.warmUp / ts);
    for (long k = 0; k < warm; ++k)
        plant.advance(ex.bias);
    const int count = static_cast<int>(std::lround(ex.duration / ts));
    const int switchSamples = static_cast<int>(std::lround(ex.switchingPeriod / ts));
    const std::vector<double> prbs = prbsSequence(count, switchSamples, ex.seed);
    u.assign(static_cast<std::size_t>(count), 0.0);
    y.assign(static_cast<std::size_t>(count), 0.0);
    for (int k = 0; k < count; ++k) {
        const double current = ex.bias + ex.amplitude * prbs[static_cast<std::size_t>(k)];
        y[static_cast<std::size_t>(k)] = plant.output();
        u[static_cast<std::size_t>(k)] = current;
        plant.advance(current);
    }
    return true;
}

namespace {

std::string trimmed(const std::string &s)
{
    return trimmedField(s);
}

bool parseNumber(const std::string &text, double &value)
{
    const std::optional<double> v = csvNumber(text);
    if (!v || !std::isfinite(*v))
        return false;
    value = *v;
    return true;
}

std::string lowered(std::string s)
{
    for (char &c : s)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

/// A positive decimal integer (a 1-based column number), else 0.
int columnNumber(const std::string &spec)
{
    const std::string t = trimmed(spec);
    if (t.empty() || t.size() > 6 ||
        !std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; }))
        return 0;
    return std::stoi(t);
}

std::string joined(const std::vector<std::string> &fields)
{
    std::string s;
    for (const std::string &f : fields)
        s += (s.empty() ? "" : ", ") + trimmed(f);
    return s;
}

} // namespace

bool readUyCsv(const std::string &path, std::vector<double> &u, std::vector<double> &y,
               std::string *error)
{
    return readUyCsv(path, "u", "y", u, y, error);
}

bool readUyCsv(const std::string &path, const std::string &uColumn, const std::string &yColumn,
               std::vector<double> &u, std::vector<double> &y, std::string *error)
{
    u.clear();
    y.clear();
    CsvReader in;
    if (!in.open(path, error))
        return false;
    const std::string specs[2] = {uColumn, yColumn};
    const char *const roles[2] = {"u", "y"};
    std::vector<std::string> fields;
    long lineNo = 0;
    int cols[2] = {-1, -1};
    bool haveLayout = false;
    std::size_t fieldCount = 0; // of the header (or of the first row of a headerless file)
    bool headerless = false;
    for (;;) {
        const CsvReader::Next next = in.next(fields);
        lineNo = in.lineNumber();
        if (next == CsvReader::Next::End)
            break;
        if (next == CsvReader::Next::TooLong)
            return fail(error, path + ": line " + std::to_string(lineNo) + " is longer than " +
                                   std::to_string(CsvReader::kMaxLineBytes / 1024) +
                                   " KiB: not a CSV file of samples");
        const std::string where = path + ": line " + std::to_string(lineNo);
        if (!haveLayout) {
            haveLayout = true;
            fieldCount = fields.size();
            bool allNumbers = true;
            double dummy = 0.0;
            for (const std::string &f : fields)
                allNumbers = allNumbers && parseNumber(f, dummy);
            headerless = allNumbers;
            if (allNumbers && columnNumber(specs[0]) == 0 && columnNumber(specs[1]) == 0)
                return fail(error, where + ": the first line is data, not a header naming the "
                                           "columns (e.g. k,t,u,y): add a header line, or give "
                                           "both columns by column number (--u 1 --y 2)");
            for (int which = 0; which < 2; ++which) {
                const std::string name = lowered(trimmed(specs[which]));
                const int number = columnNumber(specs[which]);
                if (allNumbers) {
                    // No header: column numbers, or the default u = 1, y = 2.
                    if (number > 0)
                        cols[which] = number - 1;
                    else if (name == roles[which])
                        cols[which] = which;
                    else
                        return fail(error, where + ": the file has no header, so the " +
                                               roles[which] + " column '" + specs[which] +
                                               "' must be given as a column number (1-based)");
                    continue;
                }
                for (std::size_t c = 0; c < fields.size() && cols[which] < 0; ++c)
                    if (lowered(trimmed(fields[c])) == name)
                        cols[which] = static_cast<int>(c);
                if (cols[which] < 0 && number > 0 && number <= static_cast<int>(fields.size()))
                    cols[which] = number - 1;
                if (cols[which] < 0)
                    return fail(error, where + ": the header has no column named '" + specs[which] +
                                           "' for " + roles[which] +
                                           " (columns: " + joined(fields) + ")");
            }
            if (!allNumbers)
                continue;
        }
        if (fields.size() > fieldCount)
            return fail(error, where + ", column " + std::to_string(fieldCount + 1) + ": " +
                                   std::to_string(fields.size()) + " fields where the " +
                                   (headerless ? "first row" : "header") + " has " +
                                   std::to_string(fieldCount) + ": an extra field");
        for (int which = 0; which < 2; ++which) {
            const int col = cols[which];
            if (col >= static_cast<int>(fields.size()))
                return fail(error, where + ", column " + std::to_string(col + 1) +
                                       ": missing column " + roles[which] + " (the row has " +
                                       std::to_string(fields.size()) + " fields)");
            double v = 0.0;
            if (!parseNumber(fields[static_cast<std::size_t>(col)], v))
                return fail(error, where + ", column " + std::to_string(col + 1) + ": '" +
                                       trimmed(fields[static_cast<std::size_t>(col)]) +
                                       "' is not a number (" + roles[which] + ")");
            (which == 0 ? u : y).push_back(v);
        }
    }
    if (!haveLayout)
        return fail(error, path + ": line " + std::to_string(lineNo + 1) +
                               ", column 1: the file is empty (no header, no data)");
    if (u.empty())
        return fail(error, path + ": line " + std::to_string(lineNo + 1) +
                               ", column 1: no data rows after the header");
    return true;
}

} // namespace riasmc
