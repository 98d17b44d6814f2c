#include "ui/param_editor.h"

#include "core/sample.h"

#include <QComboBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QRegularExpression>
#include <QScrollArea>
#include <QSpinBox>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <limits>

namespace riasmc::ui {

namespace {

bool parseNumber(const QString &raw, double &out)
{
    const QString t = raw.trimmed().toLower();
    if (t == QLatin1String("inf") || t == QLatin1String("+inf")) {
        out = std::numeric_limits<double>::infinity();
        return true;
    }
    if (t == QLatin1String("-inf")) {
        out = -std::numeric_limits<double>::infinity();
        return true;
    }
    bool ok = false;
    out = t.toDouble(&ok);
    return ok && !t.isEmpty();
}

QStringList listEntries(const QString &text)
{
    QString t = text.trimmed();
    if (t.startsWith(QLatin1Char('[')))
        t.remove(0, 1);
    if (t.endsWith(QLatin1Char(']')))
        t.chop(1);
    static const QRegularExpression sep(QStringLiteral("[,;\\s]+"));
    return t.split(sep, Qt::SkipEmptyParts);
}

QString num(double v)
{
    return QString::fromStdString(formatNumber(v));
}

bool samePoly(const Poly &a, const Poly &b)
{
    return a.size() == b.size() && Poly::maxAbsDifference(a, b) == 0.0;
}

bool sameParams(const RiasmcParams &a, const RiasmcParams &b)
{
    return a.na == b.na && a.nb == b.nb && a.epsilon == b.epsilon && a.chiBar == b.chiBar &&
           samePoly(a.gamma, b.gamma) && samePoly(a.theta0, b.theta0) && a.sigma0 == b.sigma0 &&
           a.r0 == b.r0 && a.fixedWeights == b.fixedWeights && samePoly(a.pFixed, b.pFixed) &&
           samePoly(a.qFixed, b.qFixed) && a.uMin == b.uMin && a.uMax == b.uMax;
}

QString shortNum(double v)
{
    if (std::abs(v) < 1e-12)
        v = 0.0;
    return QString::number(v, 'g', 6);
}

} // namespace

bool parseNumberList(const QString &text, std::vector<double> &out, QString *why)
{
    out.clear();
    const QStringList entries = listEntries(text);
    if (entries.isEmpty()) {
        if (why)
            *why = QStringLiteral("empty: expected numbers such as 1, -0.8");
        return false;
    }
    for (const QString &e : entries) {
        double v;
        if (!parseNumber(e, v)) {
            if (why)
                *why = QStringLiteral("'%1' is not a number").arg(e);
            return false;
        }
        out.push_back(v);
    }
    return true;
}

bool parseComplexList(const QString &text, std::vector<std::complex<double>> &out, QString *why)
{
    out.clear();
    QString t = text.trimmed();
    if (t.startsWith(QLatin1Char('[')))
        t.remove(0, 1);
    if (t.endsWith(QLatin1Char(']')))
        t.chop(1);
    static const QRegularExpression sep(QStringLiteral("[,;]"));
    const QStringList entries = t.split(sep, Qt::SkipEmptyParts);
    // a, a+bi, a-bi, bi, i (j is accepted for i)
    static const QRegularExpression re(QStringLiteral(
        "^([+-]?(?:\\d+\\.?\\d*|\\.\\d+)(?:e[+-]?\\d+)?)?(?:([+-])((?:\\d+\\.?\\d*|\\.\\d+)(?:e[+-]"
        "?\\d+)?)?[ij])?$"));
    static const QRegularExpression pureImag(
        QStringLiteral("^([+-]?(?:\\d+\\.?\\d*|\\.\\d+)(?:e[+-]?\\d+)?)?[ij]$"));
    for (QString e : entries) {
        e = e.trimmed().toLower().remove(QLatin1Char(' '));
        if (e.isEmpty())
            continue;
        const QRegularExpressionMatch im = pureImag.match(e);
        if (im.hasMatch()) {
            const QString mag = im.captured(1);
            double b = 1.0;
            if (!mag.isEmpty() && mag != QLatin1String("+") && mag != QLatin1String("-"))
                b = mag.toDouble();
            else if (mag == QLatin1String("-"))
                b = -1.0;
            out.emplace_back(0.0, b);
            continue;
        }
        const QRegularExpressionMatch m = re.match(e);
        if (!m.hasMatch() || m.captured(1).isEmpty()) {
            if (why)
                *why =
                    QStringLiteral("'%1' is not a number (write a pole as 0.4 or 0.3+0.2i)").arg(e);
            return false;
        }
        const double a = m.captured(1).toDouble();
        double b = 0.0;
        if (!m.captured(2).isEmpty()) {
            b = m.captured(3).isEmpty() ? 1.0 : m.captured(3).toDouble();
            if (m.captured(2) == QLatin1String("-"))
                b = -b;
        }
        out.emplace_back(a, b);
    }
    return true;
}

bool polyFromPoles(const std::vector<std::complex<double>> &poles, Poly &out, QString *why)
{
    if (static_cast<int>(poles.size()) + 1 > Poly::kCapacity) {
        if (why)
            *why = QStringLiteral("too many poles (at most %1)").arg(Poly::kCapacity - 1);
        return false;
    }
    std::vector<std::complex<double>> c{1.0};
    for (const std::complex<double> &p : poles) {
        std::vector<std::complex<double>> next(c.size() + 1, 0.0);
        for (std::size_t i = 0; i < c.size(); ++i) {
            next[i] += c[i];
            next[i + 1] -= p * c[i];
        }
        c = next;
    }
    std::vector<double> real;
    for (const std::complex<double> &v : c) {
        if (std::abs(v.imag()) > 1e-9 * std::max(1.0, std::abs(v.real()))) {
            if (why)
                *why = QStringLiteral("complex poles must come in conjugate pairs (a+bi with "
                                      "a-bi) so that Γ has real coefficients");
            return false;
        }
        // Products of decimal poles carry rounding noise (0.9 + 0.8 = 1.7000000000000002):
        // keep 12 significant digits, far below what the controller can tell apart.
        double r = v.real();
        if (r != 0.0) {
            const double scale = std::pow(10.0, 11 - std::floor(std::log10(std::abs(r))));
            r = std::round(r * scale) / scale;
        }
        real.push_back(r);
    }
    out = Poly::fromVector(real);
    return true;
}

QString formatList(const Poly &p)
{
    QStringList parts;
    for (int i = 0; i < p.size(); ++i)
        parts << num(p[i]);
    return parts.join(QStringLiteral(", "));
}

QString formatComplexList(const std::vector<std::complex<double>> &roots)
{
    QStringList parts;
    for (const std::complex<double> &r : roots) {
        const double im = std::abs(r.imag()) < 1e-12 ? 0.0 : r.imag();
        if (im == 0.0)
            parts << shortNum(r.real());
        else
            parts << shortNum(r.real()) + (im > 0 ? QStringLiteral("+") : QStringLiteral("-")) +
                         shortNum(std::abs(im)) + QLatin1Char('i');
    }
    return parts.join(QStringLiteral(", "));
}

ParamEditor::ParamEditor(QWidget *parent) : QWidget(parent)
{
    auto line = [this](const char *name, const QString &tip) {
        auto *e = new QLineEdit;
        e->setObjectName(QLatin1String(name));
        e->setToolTip(tip);
        e->setProperty("usedTip", tip);
        connect(e, &QLineEdit::textEdited, this, &ParamEditor::revalidate);
        return e;
    };
    m_na = new QSpinBox;
    m_na->setObjectName(QStringLiteral("na"));
    m_nb = new QSpinBox;
    m_nb->setObjectName(QStringLiteral("nb"));
    for (QSpinBox *s : {m_na, m_nb}) {
        s->setRange(1, kMaxOrder);
        s->setToolTip(tr("model order, 1..6 (a change resets the controller)"));
        connect(s, qOverload<int>(&QSpinBox::valueChanged), this, &ParamEditor::revalidate);
    }
    m_epsilon = line("epsilon", tr("adaptation gain ε, 0 < ε ≤ 2 (Lemma 1)"));
    m_chiBar = line("chiBar", tr("compensation threshold χ̄ > 1 (eq. 21)"));
    m_gammaCoefficients =
        line("gammaCoefficients", tr("Γ(z⁻¹) = g0 + g1 z⁻¹ + …: coefficients g0, g1, …"));
    m_gammaPoles = line("gammaPoles", tr("poles of Γ: roots of zⁿ Γ(z⁻¹), e.g. 0.4, 0.4 or "
                                         "0.3+0.2i, 0.3-0.2i; all must lie inside |z| < 1"));
    connect(m_gammaCoefficients, &QLineEdit::textEdited, this,
            &ParamEditor::onGammaCoefficientsEdited);
    connect(m_gammaPoles, &QLineEdit::textEdited, this, &ParamEditor::onGammaPolesEdited);
    m_theta0 = line("theta0", tr("θ̂(0) = b1..bnb, a1..ana (takes effect at the next reset)"));
    m_sigma0 = line("sigma0", tr("σ̂(0) ≥ 0 (takes effect at the next reset)"));
    m_r0 = line("r0", tr("r(0) > 0 (takes effect at the next reset)"));
    m_weights = new QComboBox;
    m_weights->setObjectName(QStringLiteral("weights"));
    m_weights->addItem(tr("online (Diophantine, eq. 18)"));
    m_weights->addItem(tr("fixed P̂, Q̂′ (Section VI-C)"));
    connect(m_weights, qOverload<int>(&QComboBox::currentIndexChanged), this,
            &ParamEditor::revalidate);
    m_pFixed = line("pFixed", tr("fixed P̂ = p0, p1, …"));
    m_qFixed = line("qFixed", tr("fixed Q̂′ = q0, … (Q̂ = Q̂′ (1 − z⁻¹))"));
    m_uMin = line("uMin", tr("lower input limit (empty or -inf: none)"));
    m_uMax = line("uMax", tr("upper input limit (empty or inf: none)"));
    m_roots = new QLabel;
    m_roots->setObjectName(QStringLiteral("gammaRoots"));
    m_roots->setWordWrap(true);
    m_message = new QLabel;
    m_message->setObjectName(QStringLiteral("paramMessage"));
    m_message->setWordWrap(true);
    m_message->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_target = new QLabel;
    m_target->setWordWrap(true);
    m_usage = new QLabel;
    m_usage->setObjectName(QStringLiteral("paramUsage"));
    m_usage->setWordWrap(true);
    m_usage->setStyleSheet(QStringLiteral("color: #555;"));
    m_applyButton = new QPushButton(tr("Apply"));
    m_applyButton->setObjectName(QStringLiteral("applyParams"));
    m_applyButton->setToolTip(tr("Send the edited parameters to the running loop (Ctrl+Return)"));
    m_applyButton->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_Return));
    m_revertButton = new QPushButton(tr("Revert"));
    m_revertButton->setObjectName(QStringLiteral("revertParams"));
    m_revertButton->setToolTip(tr("Back to the applied parameters"));
    connect(m_applyButton, &QPushButton::clicked, this, &ParamEditor::apply);
    connect(m_revertButton, &QPushButton::clicked, this, &ParamEditor::revert);

    auto *form = new QFormLayout;
    form->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
    auto *orders = new QHBoxLayout;
    orders->addWidget(new QLabel(tr("na")));
    orders->addWidget(m_na);
    orders->addWidget(new QLabel(tr("nb")));
    orders->addWidget(m_nb);
    orders->addStretch(1);
    form->addRow(tr("Orders"), orders);
    form->addRow(tr("ε (gain)"), m_epsilon);
    form->addRow(tr("χ̄ (threshold)"), m_chiBar);
    form->addRow(tr("Γ coefficients"), m_gammaCoefficients);
    form->addRow(tr("Γ poles"), m_gammaPoles);
    form->addRow(QString(), m_roots);
    form->addRow(tr("θ̂(0)"), m_theta0);
    form->addRow(tr("σ̂(0)"), m_sigma0);
    form->addRow(tr("r(0)"), m_r0);
    form->addRow(tr("Weights"), m_weights);
    form->addRow(tr("fixed P̂"), m_pFixed);
    form->addRow(tr("fixed Q̂′"), m_qFixed);
    form->addRow(tr("u_min"), m_uMin);
    form->addRow(tr("u_max"), m_uMax);
    form->addRow(QString(), m_usage);
    auto *buttons = new QHBoxLayout;
    buttons->addWidget(m_applyButton);
    buttons->addWidget(m_revertButton);
    buttons->addStretch(1);
    // The fields scroll; the message, Apply and Revert stay in view below them, at a fixed
    // height (a longer message does not move the buttons).
    auto *fields = new QWidget;
    auto *fieldsLayout = new QVBoxLayout(fields);
    fieldsLayout->setContentsMargins(0, 0, 0, 0);
    fieldsLayout->addLayout(form);
    fieldsLayout->addWidget(m_target);
    fieldsLayout->addStretch(1);
    auto *scroll = new QScrollArea;
    scroll->setObjectName(QStringLiteral("paramScroll"));
    scroll->setWidget(fields);
    scroll->setWidgetResizable(true);
    scroll->setFrameShape(QFrame::NoFrame);
    m_message->setFixedHeight(3 * m_message->fontMetrics().lineSpacing() + 4);
    m_message->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Fixed);
    m_message->setAlignment(Qt::AlignLeft | Qt::AlignTop);
    auto *layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->addWidget(scroll, 1);
    layout->addWidget(m_message);
    layout->addLayout(buttons);
    setParams(RiasmcParams{});
    setLive(false);
}

void ParamEditor::writeFields(const RiasmcParams &p)
{
    const QSignalBlocker b1(m_na), b2(m_nb), b3(m_weights);
    m_na->setValue(p.na);
    m_nb->setValue(p.nb);
    m_epsilon->setText(num(p.epsilon));
    m_chiBar->setText(num(p.chiBar));
    m_gammaCoefficients->setText(formatList(p.gamma));
    m_polesError.clear();
    if (p.gamma.size() > 1 && p.gamma[0] != 0.0 && p.gamma.isFinite())
        m_gammaPoles->setText(formatComplexList(p.gamma.roots()));
    else
        m_gammaPoles->clear();
    m_theta0->setText(formatList(p.theta0));
    m_sigma0->setText(num(p.sigma0));
    m_r0->setText(num(p.r0));
    m_weights->setCurrentIndex(p.fixedWeights ? 1 : 0);
    m_pFixed->setText(formatList(p.pFixed));
    m_qFixed->setText(formatList(p.qFixed));
    m_uMin->setText(std::isfinite(p.uMin) ? num(p.uMin) : QString());
    m_uMax->setText(std::isfinite(p.uMax) ? num(p.uMax) : QString());
    for (QLineEdit *e : findChildren<QLineEdit *>())
        e->setCursorPosition(0); // long lists read from their start
}

void ParamEditor::setParams(const RiasmcParams &params)
{
    m_applied = params;
    writeFields(params);
    revalidate();
}

void ParamEditor::loadEdit(const RiasmcParams &params)
{
    writeFields(params);
    revalidate();
}

void ParamEditor::markApplied(const RiasmcParams &params)
{
    m_applied = params;
    revalidate();
    m_message->setStyleSheet(QStringLiteral("color: #1a7f37;"));
    m_message->setText(m_live ? tr("Applied: sent to the running loop (a marker shows when it "
                                   "took effect).")
                              : tr("Kept: used by the next run."));
}

void ParamEditor::showRefusal(const QString &message)
{
    m_message->setStyleSheet(QStringLiteral("color: #b00020;"));
    m_message->setText(tr("Refused: %1").arg(message));
}

void ParamEditor::setLive(bool live)
{
    const bool ended = m_live && !live;
    m_live = live;
    if (ended && m_editable)
        revalidate(); // "Applied: sent to the running loop" ends with the run
    m_target->setText(live ? tr("Apply sends the change to the running loop; it takes effect at "
                                "a cycle boundary and is logged as an event.")
                           : tr("No run: Apply keeps the values for the next start."));
}

void ParamEditor::setEditable(bool editable, const QString &why)
{
    m_editable = editable;
    for (QWidget *w : findChildren<QWidget *>())
        if (w != m_message && w != m_target && w != m_usage)
            w->setEnabled(editable);
    if (!editable) {
        m_message->setStyleSheet(QString());
        m_message->setText(why);
        m_usage->clear();
    } else {
        revalidate();
    }
}

QString ParamEditor::unusedReason(const QWidget *field) const
{
    const bool fixed = m_weights->currentIndex() == 1;
    if (fixed && (field == m_gammaCoefficients || field == m_gammaPoles))
        return tr("Γ is not used with fixed weights: it only shapes the online (Diophantine) "
                  "weights. Choose online weights to use it.");
    if (!fixed && (field == m_pFixed || field == m_qFixed))
        return tr("P̂ and Q̂′ are not used with online weights: they are solved from Γ each "
                  "cycle. Choose fixed weights to set them.");
    return QString();
}

void ParamEditor::updateUsage()
{
    if (!m_editable)
        return;
    const bool fixed = m_weights->currentIndex() == 1;
    for (QWidget *f :
         std::initializer_list<QWidget *>{m_gammaCoefficients, m_gammaPoles, m_pFixed, m_qFixed}) {
        const QString why = unusedReason(f);
        f->setEnabled(why.isEmpty());
        f->setProperty("unusedWhy", why);
        f->setToolTip(why.isEmpty() ? f->property("usedTip").toString() : why);
    }
    m_roots->setEnabled(!fixed);
    m_usage->setText(fixed ? tr("Fixed weights: the controller uses ε, χ̄, θ̂(0), σ̂(0), r(0), "
                                "P̂, Q̂′ and the limits; Γ is not used (greyed).")
                           : tr("Online weights: the controller uses ε, χ̄, Γ, θ̂(0), σ̂(0), "
                                "r(0) and the limits; P̂, Q̂′ are solved each cycle (greyed)."));
}

bool ParamEditor::canApply() const
{
    return m_applyButton->isEnabled();
}

void ParamEditor::markField(QWidget *field, bool bad)
{
    field->setStyleSheet(bad ? QStringLiteral("background: #ffd9d9;") : QString());
}

void ParamEditor::onGammaCoefficientsEdited()
{
    std::vector<double> c;
    m_polesError.clear();
    if (parseNumberList(m_gammaCoefficients->text(), c, nullptr) && !c.empty() && c[0] != 0.0 &&
        c.size() <= static_cast<std::size_t>(Poly::kCapacity)) {
        const Poly g = Poly::fromVector(c);
        if (g.isFinite())
            m_gammaPoles->setText(g.size() > 1 ? formatComplexList(g.roots()) : QString());
    }
    revalidate();
}

void ParamEditor::onGammaPolesEdited()
{
    std::vector<std::complex<double>> poles;
    QString why;
    Poly g;
    if (!parseComplexList(m_gammaPoles->text(), poles, &why) || !polyFromPoles(poles, g, &why)) {
        m_polesError = tr("Γ poles: %1").arg(why);
    } else {
        m_polesError.clear();
        m_gammaCoefficients->setText(formatList(g));
    }
    revalidate();
}

void ParamEditor::showRoots(const Poly &gamma)
{
    if (gamma.size() <= 1 || gamma[0] == 0.0 || !gamma.isFinite()) {
        m_roots->setText(gamma.size() == 1 ? tr("Γ is a constant: no poles (stable)") : QString());
        m_roots->setStyleSheet(QString());
        return;
    }
    double maxModulus = 0.0;
    const bool stable = gamma.isStable(&maxModulus);
    m_roots->setText((stable ? tr("roots %1 — stable (max |z| = %2 < 1)")
                             : tr("roots %1 — UNSTABLE (max |z| = %2 ≥ 1)"))
                         .arg(formatComplexList(gamma.roots()), shortNum(maxModulus)));
    m_roots->setStyleSheet(stable ? QStringLiteral("color: #1a7f37;")
                                  : QStringLiteral("color: #b00020;"));
}

void ParamEditor::revalidate()
{
    updateUsage();
    RiasmcParams p = m_applied;
    QString error;
    QWidget *badField = nullptr;
    const QList<QWidget *> fields = {m_epsilon,    m_chiBar, m_gammaCoefficients,
                                     m_gammaPoles, m_theta0, m_sigma0,
                                     m_r0,         m_pFixed, m_qFixed,
                                     m_uMin,       m_uMax,   m_na,
                                     m_nb};
    for (QWidget *f : fields)
        markField(f, false);
    auto number = [&](QLineEdit *field, const char *name, double &out, double ifEmpty) {
        if (!error.isEmpty())
            return;
        if (field->text().trimmed().isEmpty() && !std::isnan(ifEmpty)) {
            out = ifEmpty;
            return;
        }
        if (!parseNumber(field->text(), out)) {
            error = QStringLiteral("%1 = '%2' is invalid: not a number")
                        .arg(QLatin1String(name), field->text().trimmed());
            badField = field;
        }
    };
    auto list = [&](QLineEdit *field, const char *name, Poly &out) {
        if (!error.isEmpty())
            return;
        std::vector<double> v;
        QString why;
        if (!parseNumberList(field->text(), v, &why)) {
            error = QStringLiteral("%1 = '%2' is invalid: %3")
                        .arg(QLatin1String(name), field->text().trimmed(), why);
            badField = field;
            return;
        }
        if (v.size() > static_cast<std::size_t>(Poly::kCapacity)) {
            error = QStringLiteral("%1: %2 values is too many (at most %3)")
                        .arg(QLatin1String(name))
                        .arg(v.size())
                        .arg(Poly::kCapacity);
            badField = field;
            return;
        }
        out = Poly::fromVector(v);
    };
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    p.na = m_na->value();
    p.nb = m_nb->value();
    number(m_epsilon, "epsilon", p.epsilon, nan);
    number(m_chiBar, "chi_bar", p.chiBar, nan);
    if (error.isEmpty() && !m_polesError.isEmpty()) {
        error = m_polesError;
        badField = m_gammaPoles;
    }
    list(m_gammaCoefficients, "gamma", p.gamma);
    list(m_theta0, "theta0", p.theta0);
    number(m_sigma0, "sigma0", p.sigma0, nan);
    number(m_r0, "r0", p.r0, nan);
    p.fixedWeights = m_weights->currentIndex() == 1;
    list(m_pFixed, "p_fixed", p.pFixed);
    list(m_qFixed, "q_fixed", p.qFixed);
    number(m_uMin, "u_min", p.uMin, -inf);
    number(m_uMax, "u_max", p.uMax, inf);
    if (error.isEmpty() && p.uMin == -inf && m_uMin->text().trimmed() == QLatin1String("inf")) {
        error = QStringLiteral("u_min = inf is invalid: valid is u_min < u_max");
        badField = m_uMin;
    }
    showRoots(p.gamma);
    if (error.isEmpty()) {
        if (const std::optional<ParamError> e = validate(p)) {
            error = QString::fromStdString(e->message());
            const QString name = QString::fromStdString(e->name);
            const QList<QPair<QString, QWidget *>> byName = {
                {QStringLiteral("epsilon"), m_epsilon},
                {QStringLiteral("chi_bar"), m_chiBar},
                {QStringLiteral("gamma"), m_gammaCoefficients},
                {QStringLiteral("theta0"), m_theta0},
                {QStringLiteral("sigma0"), m_sigma0},
                {QStringLiteral("r0"), m_r0},
                {QStringLiteral("p_fixed"), m_pFixed},
                {QStringLiteral("q_fixed"), m_qFixed},
                {QStringLiteral("u_min"), m_uMin},
                {QStringLiteral("u_max"), m_uMax},
                {QStringLiteral("na"), m_na},
                {QStringLiteral("nb"), m_nb}};
            for (const auto &[key, widget] : byName)
                if (name == key)
                    badField = widget;
            if (name == QLatin1String("gamma"))
                markField(m_gammaPoles, true);
        }
    }
    if (badField)
        markField(badField, true);
    m_reason = error;
    const bool valid = error.isEmpty();
    m_edited = valid ? std::optional<RiasmcParams>(p) : std::nullopt;
    const bool changed = valid && !sameParams(p, m_applied);
    m_applyButton->setEnabled(m_editable && valid && changed);
    m_revertButton->setEnabled(m_editable && (!valid || changed));
    if (!valid) {
        m_message->setStyleSheet(QStringLiteral("color: #b00020;"));
        m_message->setText(error);
    } else {
        m_message->setStyleSheet(QString());
        m_message->setText(changed ? tr("Valid — not applied yet.") : tr("Parameters as applied."));
    }
}

void ParamEditor::apply()
{
    if (!m_edited || !m_applyButton->isEnabled())
        return;
    emit applyRequested(*m_edited);
}

void ParamEditor::revert()
{
    writeFields(m_applied);
    revalidate();
}

} // namespace riasmc::ui
