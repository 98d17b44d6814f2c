#include "ui/settings_form.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QLineEdit>
#include <QRegularExpression>
#include <QSpinBox>
#include <algorithm>
#include <cmath>

namespace riasmc::ui {

namespace {

QString q(const std::string &s)
{
    return QString::fromStdString(s);
}

/// Numbers change only by typing (no wheel, no arrow keys, no step buttons).
class TypedSpinBox : public QSpinBox
{
public:
    TypedSpinBox() { setButtonSymbols(QAbstractSpinBox::NoButtons); }

protected:
    StepEnabled stepEnabled() const override { return StepNone; }
};

/// A real number shown as typed ("0.5 kg", "2e-06 m", "45 W/(m²K)"), not padded to a fixed
/// number of decimals nor rounded to them: a physical setting spans many magnitudes (a wire
/// diameter in metres, a sensor noise of micrometres).
class TypedDoubleSpinBox : public QDoubleSpinBox
{
public:
    TypedDoubleSpinBox()
    {
        setButtonSymbols(QAbstractSpinBox::NoButtons);
        // The value is kept as given, not rounded to a number of decimals (a QDoubleSpinBox
        // rounds to its decimals; 323 is its most): the text shows 10 digits.
        setDecimals(323);
    }
    /// The bounds themselves refused (an open range: "> 0"), and whole numbers only.
    void setStrict(bool minOpen, bool maxOpen, bool whole)
    {
        m_minOpen = minOpen;
        m_maxOpen = maxOpen;
        m_whole = whole;
    }

protected:
    StepEnabled stepEnabled() const override { return StepNone; }
    QString textFromValue(double v) const override { return locale().toString(v, 'g', 10); }
    double valueFromText(const QString &text) const override
    {
        double v = 0.0;
        parse(text, &v);
        return v;
    }
    QValidator::State validate(QString &input, int &) const override
    {
        double v = 0.0;
        if (parse(input, &v)) {
            const bool inside = (m_minOpen ? v > minimum() : v >= minimum()) &&
                                (m_maxOpen ? v < maximum() : v <= maximum());
            if (inside && (!m_whole || std::floor(v) == v))
                return QValidator::Acceptable;
            if (inside || v == minimum() || v == maximum())
                return QValidator::Intermediate; // "0" of "0.5", "2.5" of "2.5e3"
            // More digits only move it further out: refused at the key press (as a standard
            // spin box does); below the range it may still become valid ("0.0" of "0.07").
            if ((v > maximum() && v > 0) || (v < minimum() && v < 0))
                return QValidator::Invalid;
            return QValidator::Intermediate;
        }
        // A number being typed: "", "-", "1e", "0." ...
        static const QRegularExpression partial(
            QStringLiteral("^[-+]?[0-9]*[.,]?[0-9]*([eE][-+]?[0-9]*)?$"));
        return partial.match(strip(input)).hasMatch() ? QValidator::Intermediate
                                                      : QValidator::Invalid;
    }

    void fixup(QString &input) const override
    {
        input = prefix() + textFromValue(value()) + suffix(); // back to the value in use
    }

private:
    bool m_minOpen = false, m_maxOpen = false, m_whole = false;

    QString strip(QString text) const
    {
        if (!suffix().isEmpty() && text.endsWith(suffix()))
            text.chop(suffix().size());
        if (!prefix().isEmpty() && text.startsWith(prefix()))
            text.remove(0, prefix().size());
        return text.trimmed();
    }
    bool parse(const QString &text, double *out) const
    {
        const QString t = strip(text);
        bool ok = false;
        double v = locale().toDouble(t, &ok);
        if (!ok)
            v = t.toDouble(&ok); // "0.5" in any locale
        if (ok && std::isfinite(v))
            *out = v;
        return ok && std::isfinite(v);
    }
};

/// A typed spin box (TypedSpinBox, TypedDoubleSpinBox) of a number setting: the range, the
/// value (an integer or a real number, whichever the setting holds) and the unit as suffix.
template <class Box, class T>
Box *numberField(const SettingSpec &spec, const SettingValue &value, T lo, T hi)
{
    auto *box = new Box;
    box->setRange(lo, hi);
    if (const long long *i = std::get_if<long long>(&value))
        box->setValue(static_cast<T>(*i));
    else if (const double *d = std::get_if<double>(&value))
        box->setValue(static_cast<T>(*d));
    if (!spec.unit.empty())
        box->setSuffix(QLatin1Char(' ') + q(spec.unit));
    return box;
}

} // namespace

SettingsForm::SettingsForm(const QString &objectPrefix, QWidget *parent)
    : QWidget(parent), m_prefix(objectPrefix)
{
    m_form = new QFormLayout(this);
    m_form->setContentsMargins(0, 0, 0, 0);
    // A row whose label and field do not fit side by side puts its field under its label:
    // the form never asks the side panel for more than its width (a wide number box beside
    // its label made the Device tab scroll sideways at 1024x700).
    m_form->setRowWrapPolicy(QFormLayout::WrapLongRows);
}

QWidget *SettingsForm::makeField(const SettingSpec &spec, const SettingValue &value)
{
    if (m_hook)
        if (QWidget *custom = m_hook(spec, value)) {
            if (auto *c = qobject_cast<QComboBox *>(custom))
                connect(c, &QComboBox::currentTextChanged, this, &SettingsForm::edited);
            return custom;
        }
    switch (spec.type) {
    case SettingSpec::Type::Bool: {
        auto *c = new QCheckBox;
        if (const bool *b = std::get_if<bool>(&value))
            c->setChecked(*b);
        connect(c, &QCheckBox::toggled, this, &SettingsForm::edited);
        return c;
    }
    case SettingSpec::Type::Int:
        if (spec.hasRange && (spec.min < -2e9 || spec.max > 2e9)) {
            // Beyond an int (a 64-bit seed): a real-number box that takes whole numbers.
            auto *s = numberField<TypedDoubleSpinBox>(spec, value, spec.min, spec.max);
            s->setStrict(spec.minOpen, spec.maxOpen, true);
            connect(s, qOverload<double>(&QDoubleSpinBox::valueChanged), this,
                    &SettingsForm::edited);
            return s;
        } else {
            auto *s = numberField<TypedSpinBox>(
                spec, value,
                spec.hasRange ? static_cast<int>(std::max(spec.min, -2e9)) : -2000000000,
                spec.hasRange ? static_cast<int>(std::min(spec.max, 2e9)) : 2000000000);
            connect(s, qOverload<int>(&QSpinBox::valueChanged), this, &SettingsForm::edited);
            return s;
        }
    case SettingSpec::Type::Double: {
        auto *s = numberField<TypedDoubleSpinBox>(spec, value, spec.hasRange ? spec.min : -1e12,
                                                  spec.hasRange ? spec.max : 1e12);
        s->setStrict(spec.hasRange && spec.minOpen, spec.hasRange && spec.maxOpen, false);
        connect(s, qOverload<double>(&QDoubleSpinBox::valueChanged), this, &SettingsForm::edited);
        return s;
    }
    case SettingSpec::Type::Choice: {
        auto *c = new QComboBox;
        for (const std::string &choice : spec.choices)
            c->addItem(q(choice));
        if (const std::string *v = std::get_if<std::string>(&value))
            c->setCurrentText(q(*v));
        connect(c, &QComboBox::currentTextChanged, this, &SettingsForm::edited);
        return c;
    }
    case SettingSpec::Type::String:
        break;
    }
    auto *e = new QLineEdit;
    if (const std::string *v = std::get_if<std::string>(&value))
        e->setText(q(*v));
    e->setCursorPosition(0);
    connect(e, &QLineEdit::textEdited, this, &SettingsForm::edited);
    return e;
}

void SettingsForm::build(const std::vector<SettingSpec> &specs, const Settings &values)
{
    while (m_form->rowCount() > 0)
        m_form->removeRow(0); // deletes the rows' widgets
    m_fields.clear();
    m_specs = specs;
    for (const SettingSpec &spec : m_specs) {
        const auto given = values.find(spec.key);
        const SettingValue value = given != values.end() ? given->second : spec.defaultValue;
        QWidget *field = makeField(spec, value);
        field->setObjectName(m_prefix + q(spec.key));
        QString tip = q(spec.help);
        if (spec.hasRange)
            tip += (tip.isEmpty() ? QString() : QStringLiteral("\n")) +
                   tr("valid: %1 %2 value %3 %4")
                       .arg(spec.min)
                       .arg(spec.minOpen ? QStringLiteral("<") : QStringLiteral("≤"))
                       .arg(spec.maxOpen ? QStringLiteral("<") : QStringLiteral("≤"))
                       .arg(spec.max);
        field->setToolTip(tip);
        m_form->addRow(q(spec.label.empty() ? spec.key : spec.label), field);
        m_fields[spec.key] = field;
    }
}

QWidget *SettingsForm::field(const std::string &key) const
{
    const auto it = m_fields.find(key);
    return it == m_fields.end() ? nullptr : it->second;
}

Settings SettingsForm::values() const
{
    Settings out;
    for (const SettingSpec &spec : m_specs) {
        QWidget *w = field(spec.key);
        if (!w)
            continue;
        switch (spec.type) {
        case SettingSpec::Type::Bool:
            out[spec.key] = static_cast<QCheckBox *>(w)->isChecked();
            break;
        case SettingSpec::Type::Int:
            if (auto *d = qobject_cast<QDoubleSpinBox *>(w))
                out[spec.key] = static_cast<long long>(d->value());
            else
                out[spec.key] = static_cast<long long>(static_cast<QSpinBox *>(w)->value());
            break;
        case SettingSpec::Type::Double:
            out[spec.key] = static_cast<QDoubleSpinBox *>(w)->value();
            break;
        case SettingSpec::Type::Choice:
            out[spec.key] = static_cast<QComboBox *>(w)->currentText().toStdString();
            break;
        case SettingSpec::Type::String:
            if (auto *c = qobject_cast<QComboBox *>(w))
                out[spec.key] = c->currentText().toStdString();
            else if (auto *e = qobject_cast<QLineEdit *>(w))
                out[spec.key] = e->text().toStdString();
            break;
        }
    }
    return out;
}

} // namespace riasmc::ui
