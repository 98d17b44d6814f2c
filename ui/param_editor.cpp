#include "ui/param_editor.h"

#include "app/param_json.h"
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

/// The entries of a list typed as "[a, b]" or "a b": the brackets dropped, split at sep.
QStringList listEntries(const QString &text, const QRegularExpression &sep)
{
    QString t = text.trimmed();
    if (t.startsWith(QLatin1Char('[')))
        t.remove(0, 1);
    if (t.endsWith(QLatin1Char(']')))
        t.chop(1);
    return t.split(sep, Qt::SkipEmptyParts);
}

/// Numbers: separated by commas, semicolons or white space.
QStringList listEntries(const QString &text)
{
    static const QRegularExpression sep(QStringLiteral("[,;\\s]+"));
    return listEntries(text, sep);
}

QString num(double v)
{
    return QString::fromStdString(formatNumber(v));
}

QString shortNum(double v)
{
    if (std::abs(v) < 1e-12)
        v = 0.0;
    return QString::number(v, 'g', 6);
}

/// A field's text with 6 significant digits per value (a tuned 0.12345678901234567 reads
/// 0.123457), the exact values kept beside it: while the text is the one shown, the field
/// stands for them (nothing is rounded by loading a set and applying it untouched).
void showExact(QLineEdit *edit, const std::vector<double> &values, const QString &shown)
{
    QVariantList exact;
    for (double v : values)
        exact << v;
    edit->setText(shown);
    edit->setProperty("exactText", shown);
    edit->setProperty("exactValues", exact);
}

/// The exact values of a field whose text is still the one showExact() showed.
std::optional<std::vector<double>> exactValues(const QLineEdit *edit, const QString &trimmed)
{
    const QVariant shown = edit->property("exactText");
    if (!shown.isValid() || shown.toString().trimmed() != trimmed)
        return std::nullopt;
    std::vector<double> out;
    for (const QVariant &v : edit->property("exactValues").toList())
        out.push_back(v.toDouble());
    return out;
}

/// The first mode (its choice index) of a ParamSpec::modes mask.
int firstMode(unsigned modes)
{
    int i = 0;
    while (i < 32 && !(modes & (1u << i)))
        ++i;
    return i;
}

QString shortList(const Poly &p)
{
    QStringList parts;
    for (int i = 0; i < p.size(); ++i)
        parts << shortNum(p[i]);
    return parts.join(QStringLiteral(", "));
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
    // Commas or semicolons only: "1 + 2i" holds spaces.
    static const QRegularExpression sep(QStringLiteral("[,;]"));
    const QStringList entries = listEntries(text, sep);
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
    m_message = new QLabel;
    m_message->setWordWrap(true);
    m_message->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_target = new QLabel;
    m_target->setWordWrap(true);
    m_usage = new QLabel;
    m_usage->setWordWrap(true);
    m_usage->setStyleSheet(QStringLiteral("color: #555;"));
    m_applyButton = new QPushButton(tr("Apply"));
    m_applyButton->setToolTip(tr("Send the edited parameters to the running loop (Ctrl+Return)"));
    m_applyButton->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_Return));
    m_revertButton = new QPushButton(tr("Revert"));
    m_revertButton->setToolTip(tr("Back to the applied parameters"));
    connect(m_applyButton, &QPushButton::clicked, this, &ParamEditor::apply);
    connect(m_revertButton, &QPushButton::clicked, this, &ParamEditor::revert);

    auto *buttons = new QHBoxLayout;
    buttons->addWidget(m_applyButton);
    buttons->addWidget(m_revertButton);
    buttons->addStretch(1);
    // The fields scroll; the message, Apply and Revert stay in view below them, at a fixed
    // height (a longer message does not move the buttons).
    m_scroll = new QScrollArea;
    m_scroll->setWidgetResizable(true);
    m_scroll->setFrameShape(QFrame::NoFrame);
    m_message->setFixedHeight(3 * m_message->fontMetrics().lineSpacing() + 4);
    m_message->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Fixed);
    m_message->setAlignment(Qt::AlignLeft | Qt::AlignTop);
    auto *layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->addWidget(m_scroll, 1);
    layout->addWidget(m_message);
    layout->addLayout(buttons);
    setTable(riasmcParamTable());
    setLive(false);
}

QString ParamEditor::widgetName(const std::string &key) const
{
    const QString k = QString::fromStdString(key);
    if (m_table->name() != "riasmc") {
        QString n = k;
        n.replace(QLatin1Char('.'), QLatin1Char('_'));
        const QString prefix = QString::fromStdString(m_table->name()) + QLatin1Char('_');
        return n.startsWith(prefix) ? n : prefix + n;
    }
    QString n;
    bool upper = false;
    for (const QChar c : k) {
        if (c == QLatin1Char('_') || c == QLatin1Char('.')) {
            upper = true;
            continue;
        }
        n += upper ? c.toUpper() : c;
        upper = false;
    }
    return n;
}

void ParamEditor::setTable(const ParamTable &table)
{
    m_table = &table;
    buildForm();
    setValues(table.defaults());
}

void ParamEditor::buildForm()
{
    const ParamTable &t = *m_table;
    const QString prefix =
        t.name() == "riasmc" ? QString() : QString::fromStdString(t.name()) + QLatin1Char('_');
    m_message->setObjectName(prefix + QStringLiteral("paramMessage"));
    m_target->setObjectName(prefix + QStringLiteral("paramTarget"));
    m_usage->setObjectName(prefix + QStringLiteral("paramUsage"));
    m_applyButton->setObjectName(prefix + QStringLiteral("applyParams"));
    m_revertButton->setObjectName(prefix + QStringLiteral("revertParams"));
    m_scroll->setObjectName(prefix + QStringLiteral("paramScroll"));

    auto *fields = new QWidget;
    auto *form = new QFormLayout;
    form->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
    m_rows.assign(static_cast<std::size_t>(t.size()), Row{});
    for (int i = 0; i < t.size(); ++i) {
        const ParamSpec &spec = t.spec(i);
        Row &row = m_rows[static_cast<std::size_t>(i)];
        QString tip = QString::fromStdString(spec.help);
        if (!spec.unit.empty())
            tip += QStringLiteral(" [%1]").arg(QString::fromStdString(spec.unit));
        tip += QStringLiteral(" — controller.%1").arg(QString::fromStdString(spec.key));
        const QString name = widgetName(spec.key);
        const QString label = QString::fromStdString(spec.label);
        switch (spec.kind) {
        case ParamKind::Int: {
            auto *box = new QSpinBox;
            box->setRange(static_cast<int>(std::max(spec.lo, -1e9)),
                          static_cast<int>(std::min(spec.hi, 1e9)));
            connect(box, qOverload<int>(&QSpinBox::valueChanged), this, &ParamEditor::revalidate);
            row.field = box;
            form->addRow(label, box);
            break;
        }
        case ParamKind::Choice: {
            auto *box = new QComboBox;
            const auto &texts = spec.choiceLabels.empty() ? spec.choices : spec.choiceLabels;
            for (const std::string &c : texts)
                box->addItem(QString::fromStdString(c));
            connect(box, qOverload<int>(&QComboBox::currentIndexChanged), this,
                    &ParamEditor::revalidate);
            row.field = box;
            form->addRow(label, box);
            break;
        }
        case ParamKind::Number:
        case ParamKind::List: {
            auto *edit = new QLineEdit;
            connect(edit, &QLineEdit::textEdited, this, &ParamEditor::revalidate);
            row.field = edit;
            if (spec.polynomial) {
                connect(edit, &QLineEdit::textEdited, this, [this, i] { onCoefficientsEdited(i); });
                row.poles = new QLineEdit;
                row.poles->setObjectName(name + QStringLiteral("Poles"));
                const QString polesTip =
                    tr("poles of %1: roots of zⁿ %1(z⁻¹), e.g. 0.4, 0.4 or 0.3+0.2i, 0.3-0.2i; "
                       "all must lie inside |z| < 1")
                        .arg(label);
                row.poles->setToolTip(polesTip);
                row.poles->setProperty("usedTip", polesTip);
                connect(row.poles, &QLineEdit::textEdited, this, [this, i] { onPolesEdited(i); });
                row.roots = new QLabel;
                row.roots->setObjectName(name + QStringLiteral("Roots"));
                row.roots->setWordWrap(true);
                // Greyed (not used in the chosen mode), the row says why and offers the mode
                // that uses it (an edit, applied with the rest).
                if (!spec.unusedWhy.empty() && m_table->modeRow() >= 0) {
                    const ParamSpec &mode = m_table->spec(m_table->modeRow());
                    const auto want = static_cast<std::size_t>(firstMode(spec.modes));
                    if (want < mode.choices.size()) {
                        row.useMode =
                            new QPushButton(tr("Use %1 %2")
                                                .arg(QString::fromStdString(mode.choices[want]),
                                                     QString::fromStdString(mode.label).toLower()));
                        row.useMode->setObjectName(name + QStringLiteral("UseMode"));
                        row.useMode->setToolTip(
                            tr("Chooses %1 above, so that %2 is used (then Apply)")
                                .arg(QString::fromStdString(mode.label), label));
                        row.useMode->hide();
                        connect(row.useMode, &QPushButton::clicked, this,
                                [this, i] { useModeOf(i); });
                    }
                }
                form->addRow(tr("%1 coefficients").arg(label), edit);
                form->addRow(tr("%1 poles").arg(label), row.poles);
                if (row.useMode) {
                    auto *rootsRow = new QHBoxLayout;
                    rootsRow->setContentsMargins(0, 0, 0, 0);
                    rootsRow->addWidget(row.roots, 1);
                    rootsRow->addWidget(row.useMode, 0, Qt::AlignTop);
                    form->addRow(QString(), rootsRow);
                } else {
                    form->addRow(QString(), row.roots);
                }
            } else {
                form->addRow(label, edit);
            }
            break;
        }
        }
        row.field->setObjectName(spec.polynomial ? name + QStringLiteral("Coefficients") : name);
        row.field->setToolTip(tip);
        row.field->setProperty("usedTip", tip);
    }
    form->addRow(QString(), m_usage);
    auto *fieldsLayout = new QVBoxLayout(fields);
    fieldsLayout->setContentsMargins(0, 0, 0, 0);
    fieldsLayout->addLayout(form);
    fieldsLayout->addWidget(m_target);
    fieldsLayout->addStretch(1);
    // m_usage and m_target move to the new form before the old one goes.
    m_scroll->setWidget(fields);
}

int ParamEditor::rowOf(const QWidget *field) const
{
    for (std::size_t i = 0; i < m_rows.size(); ++i)
        if (m_rows[i].field == field || (field && m_rows[i].poles == field))
            return static_cast<int>(i);
    return -1;
}

QWidget *ParamEditor::field(const QString &key) const
{
    const int i = m_table->find(key.toStdString());
    return i < 0 ? nullptr : m_rows[static_cast<std::size_t>(i)].field;
}

void ParamEditor::writeFields(const ParamValues &v)
{
    for (int i = 0; i < m_table->size() && i < v.rows; ++i) {
        const ParamSpec &spec = m_table->spec(i);
        Row &row = m_rows[static_cast<std::size_t>(i)];
        const QSignalBlocker block(row.field);
        switch (spec.kind) {
        case ParamKind::Int:
            static_cast<QSpinBox *>(row.field)->setValue(static_cast<int>(v.number(i)));
            break;
        case ParamKind::Choice:
            static_cast<QComboBox *>(row.field)->setCurrentIndex(static_cast<int>(v.number(i)));
            break;
        case ParamKind::Number: {
            const double x = v.number(i);
            showExact(static_cast<QLineEdit *>(row.field), {x},
                      std::isinf(x) && spec.allowInfinite ? QString() : shortNum(x));
            break;
        }
        case ParamKind::List: {
            const Poly p = Poly::fromArray(v.at(i), std::min(v.length(i), Poly::kCapacity));
            showExact(static_cast<QLineEdit *>(row.field),
                      std::vector<double>(p.data(), p.data() + p.size()), shortList(p));
            if (row.poles) {
                row.polesError.clear();
                if (p.size() > 1 && p[0] != 0.0 && p.isFinite())
                    row.poles->setText(formatComplexList(p.roots()));
                else
                    row.poles->clear();
            }
            break;
        }
        }
    }
    for (QLineEdit *e : findChildren<QLineEdit *>())
        e->setCursorPosition(0); // long lists read from their start
}

void ParamEditor::setValues(const ParamValues &values)
{
    m_applied = values;
    writeFields(values);
    revalidate();
}

bool ParamEditor::setController(const QString &type, const QJsonObject &controller, QString *why)
{
    const ParamTable &t = app::paramTableFor(type);
    if (&t != m_table) {
        m_table = &t;
        buildForm();
    }
    try {
        setValues(t.normalised(app::readParams(t, controller, t.defaults())));
    } catch (const app::ConfigError &e) {
        setValues(t.defaults());
        if (why)
            *why = e.message;
        return false;
    }
    return true;
}

void ParamEditor::loadValues(const ParamValues &values)
{
    writeFields(values);
    revalidate();
}

bool ParamEditor::loadJson(const QJsonObject &controller, QString *why)
{
    try {
        loadValues(m_table->normalised(app::readParams(*m_table, controller, m_applied)));
    } catch (const app::ConfigError &e) {
        if (why)
            *why = e.message;
        return false;
    }
    return true;
}

void ParamEditor::setParams(const RiasmcParams &params)
{
    if (m_table != &riasmcParamTable())
        setTable(riasmcParamTable());
    setValues(riasmcParamTable().values(params));
}

RiasmcParams ParamEditor::applied() const
{
    return riasmcParamTable().toParams(m_applied);
}

std::optional<RiasmcParams> ParamEditor::edited() const
{
    if (!m_edited || m_table != &riasmcParamTable())
        return std::nullopt;
    return riasmcParamTable().toParams(*m_edited);
}

void ParamEditor::markApplied(const RiasmcParams &params)
{
    markApplied(riasmcParamTable().values(params));
}

void ParamEditor::markApplied(const ParamValues &values)
{
    m_applied = values;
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

ParamValues ParamEditor::modeProbe() const
{
    ParamValues v = m_applied;
    const int modeRow = m_table->modeRow();
    if (modeRow >= 0 && modeRow < v.rows)
        v.set(modeRow, static_cast<QComboBox *>(m_rows[static_cast<std::size_t>(modeRow)].field)
                           ->currentIndex());
    return v;
}

QString ParamEditor::unusedReason(const QWidget *field) const
{
    const int i = rowOf(field);
    if (i < 0 && field) { // a polynomial row's roots label
        for (std::size_t r = 0; r < m_rows.size(); ++r)
            if (m_rows[r].roots == field)
                return unusedReason(m_rows[r].field);
        return QString();
    }
    if (i < 0 || m_table->used(i, modeProbe()))
        return QString();
    return QString::fromStdString(m_table->spec(i).unusedWhy);
}

void ParamEditor::updateUsage()
{
    if (!m_editable)
        return;
    const ParamValues probe = modeProbe();
    QStringList usedLabels, unusedLabels;
    for (int i = 0; i < m_table->size(); ++i) {
        const Row &row = m_rows[static_cast<std::size_t>(i)];
        const bool used = m_table->used(i, probe);
        const QString why = used ? QString() : QString::fromStdString(m_table->spec(i).unusedWhy);
        for (QWidget *f : {row.field, static_cast<QWidget *>(row.poles)}) {
            if (!f)
                continue;
            f->setEnabled(used);
            f->setProperty("unusedWhy", why);
            f->setToolTip(used ? f->property("usedTip").toString() : why);
        }
        if (row.roots)
            row.roots->setEnabled(used);
        if (i != m_table->modeRow())
            (used ? usedLabels : unusedLabels) << QString::fromStdString(m_table->spec(i).label);
    }
    const int modeRow = m_table->modeRow();
    if (modeRow < 0) {
        m_usage->clear();
        return;
    }
    const auto *box = static_cast<QComboBox *>(m_rows[static_cast<std::size_t>(modeRow)].field);
    const QString mode = QString::fromStdString(
        m_table->spec(modeRow).choices[static_cast<std::size_t>(std::max(0, box->currentIndex()))]);
    QString text = tr("%1 %2: the controller uses %3")
                       .arg(mode.left(1).toUpper() + mode.mid(1),
                            QString::fromStdString(m_table->spec(modeRow).label).toLower(),
                            usedLabels.join(QStringLiteral(", ")));
    if (!unusedLabels.isEmpty())
        text += tr("; %1 %2 not used (greyed)")
                    .arg(unusedLabels.join(QStringLiteral(", ")),
                         unusedLabels.size() == 1 ? tr("is") : tr("are"));
    m_usage->setText(text + QLatin1Char('.'));
}

bool ParamEditor::canApply() const
{
    return m_applyButton->isEnabled();
}

void ParamEditor::markField(QWidget *field, bool bad)
{
    field->setStyleSheet(bad ? QStringLiteral("background: #ffd9d9;") : QString());
}

void ParamEditor::onCoefficientsEdited(int i)
{
    Row &row = m_rows[static_cast<std::size_t>(i)];
    std::vector<double> c;
    row.polesError.clear();
    if (parseNumberList(static_cast<QLineEdit *>(row.field)->text(), c, nullptr) && !c.empty() &&
        c[0] != 0.0 && c.size() <= static_cast<std::size_t>(Poly::kCapacity)) {
        const Poly g = Poly::fromVector(c);
        if (g.isFinite())
            row.poles->setText(g.size() > 1 ? formatComplexList(g.roots()) : QString());
    }
    revalidate();
}

void ParamEditor::onPolesEdited(int i)
{
    Row &row = m_rows[static_cast<std::size_t>(i)];
    std::vector<std::complex<double>> poles;
    QString why;
    Poly g;
    if (!parseComplexList(row.poles->text(), poles, &why) || !polyFromPoles(poles, g, &why)) {
        row.polesError =
            tr("%1 poles: %2").arg(QString::fromStdString(m_table->spec(i).label), why);
    } else {
        row.polesError.clear();
        showExact(static_cast<QLineEdit *>(row.field),
                  std::vector<double>(g.data(), g.data() + g.size()), shortList(g));
    }
    revalidate();
}

void ParamEditor::useModeOf(int i)
{
    const int modeRow = m_table->modeRow();
    if (modeRow < 0 || !m_editable)
        return;
    auto *box = qobject_cast<QComboBox *>(m_rows[static_cast<std::size_t>(modeRow)].field);
    const int want = firstMode(m_table->spec(i).modes);
    if (!box || want >= box->count())
        return;
    box->setCurrentIndex(want); // as a pick in its pop-up: an edit, revalidated
    box->setFocus(Qt::OtherFocusReason);
}

void ParamEditor::showRoots(const Row &row, const Poly &p)
{
    if (p.size() <= 1 || p[0] == 0.0 || !p.isFinite()) {
        row.roots->setText(p.size() == 1 ? tr("a constant: no poles (stable)") : QString());
        row.roots->setStyleSheet(QString());
        return;
    }
    double maxModulus = 0.0;
    const bool stable = p.isStable(&maxModulus);
    row.roots->setText((stable ? tr("roots %1 — stable (max |z| = %2 < 1)")
                               : tr("roots %1 — UNSTABLE (max |z| = %2 ≥ 1)"))
                           .arg(formatComplexList(p.roots()), shortNum(maxModulus)));
    row.roots->setStyleSheet(stable ? QStringLiteral("color: #1a7f37;")
                                    : QStringLiteral("color: #b00020;"));
}

void ParamEditor::revalidate()
{
    updateUsage();
    QString error;
    QWidget *badField = nullptr;
    ParamValues v;
    const ParamValues defaults = m_table->defaults();
    for (int i = 0; i < m_table->size(); ++i) {
        const ParamSpec &spec = m_table->spec(i);
        Row &row = m_rows[static_cast<std::size_t>(i)];
        markField(row.field, false);
        if (row.poles)
            markField(row.poles, false);
        const QString key = QStringLiteral("controller.") + QString::fromStdString(spec.key);
        auto refuse = [&](const QString &text, QWidget *where) {
            if (error.isEmpty()) {
                error = text;
                badField = where;
            }
        };
        switch (spec.kind) {
        case ParamKind::Int:
            v.append(static_cast<double>(static_cast<QSpinBox *>(row.field)->value()));
            break;
        case ParamKind::Choice:
            v.append(static_cast<double>(static_cast<QComboBox *>(row.field)->currentIndex()));
            break;
        case ParamKind::Number: {
            const QString text = static_cast<QLineEdit *>(row.field)->text().trimmed();
            double x = 0.0;
            const double none = defaults.number(i);
            const auto exact = exactValues(static_cast<QLineEdit *>(row.field), text);
            if (exact && exact->size() == 1)
                x = exact->front(); // as loaded, not as rounded for the eye
            else if (text.isEmpty() && spec.allowInfinite && std::isinf(none))
                x = none; // empty: no limit, as by default (u_min -inf, u_max inf)
            else if (!parseNumber(text, x))
                refuse(QStringLiteral("%1 = '%2' is invalid: not a number").arg(key, text),
                       row.field);
            v.append(x);
            break;
        }
        case ParamKind::List: {
            const QString text = static_cast<QLineEdit *>(row.field)->text().trimmed();
            std::vector<double> list;
            QString why;
            if (row.poles && !row.polesError.isEmpty())
                refuse(row.polesError, row.poles);
            if (const auto exact = exactValues(static_cast<QLineEdit *>(row.field), text);
                exact && !exact->empty())
                list = *exact; // as loaded, not as rounded for the eye
            else if (!parseNumberList(text, list, &why))
                refuse(QStringLiteral("%1 = '%2' is invalid: %3").arg(key, text, why), row.field);
            else if (list.size() > static_cast<std::size_t>(spec.maxCount))
                refuse(QStringLiteral("%1: %2 values is too many (at most %3)")
                           .arg(key)
                           .arg(list.size())
                           .arg(spec.maxCount),
                       row.field);
            if (list.size() > static_cast<std::size_t>(spec.maxCount))
                list.resize(static_cast<std::size_t>(spec.maxCount));
            v.append(list.data(), static_cast<int>(list.size()));
            if (row.roots)
                showRoots(row, Poly::fromVector(list));
            break;
        }
        }
    }
    if (error.isEmpty()) {
        if (const std::optional<ParamError> e = m_table->validate(v)) {
            error = QString::fromStdString(e->message("controller."));
            // The row the refusal names ("pid.u_max" names the row u_max).
            std::string name = e->name;
            int row = m_table->find(name);
            for (int i = 0; row < 0 && i < m_table->size(); ++i) {
                const std::string &k = m_table->spec(i).key;
                if (name.size() > k.size() &&
                    name.compare(name.size() - k.size(), k.size(), k) == 0)
                    row = i;
            }
            if (row >= 0) {
                const Row &r = m_rows[static_cast<std::size_t>(row)];
                badField = r.field;
                if (r.poles)
                    markField(r.poles, true);
            }
        }
    }
    {
        const ParamValues probe = modeProbe();
        for (int i = 0; i < m_table->size(); ++i) {
            const Row &row = m_rows[static_cast<std::size_t>(i)];
            if (!row.useMode)
                continue;
            const bool unused = m_editable && !m_table->used(i, probe);
            row.useMode->setVisible(unused);
            if (unused) { // said in the row itself, not only in a greyed field's tooltip
                row.roots->setText(QString::fromStdString(m_table->spec(i).unusedWhy));
                row.roots->setStyleSheet(QStringLiteral("color: #555;"));
            }
        }
    }
    if (badField)
        markField(badField, true);
    m_reason = error;
    const bool valid = error.isEmpty();
    m_edited = valid ? std::optional<ParamValues>(v) : std::nullopt;
    const bool changed = valid && v != m_applied;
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
