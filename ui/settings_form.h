#pragma once
// A form built from a settings schema (core/setting_spec.h): per SettingSpec a check box, a
// spin box (with its unit and range), a line edit or a choice, labelled, with its help and
// valid range as the tooltip. The one form builder of the GUI: the device panel renders a
// backend's settings with it, the plant form the simulated plant's.
//
// Numbers change only by typing: no wheel, no arrow keys, no step buttons (settings scale
// what reaches the hardware, and a scrolled form must not edit them).
//
// Threading: GUI thread only.

#include "core/setting_spec.h"

#include <QString>
#include <QWidget>
#include <functional>
#include <map>

class QFormLayout;

namespace riasmc::ui {

class SettingsForm : public QWidget
{
    Q_OBJECT
public:
    /// objectPrefix names every field: prefix + key (e.g. "device_port").
    explicit SettingsForm(const QString &objectPrefix, QWidget *parent = nullptr);

    /// A field the owner builds itself for a spec (e.g. a list of serial ports), or null for
    /// the standard one. Its value is read as for the spec's type (a combo box's text for
    /// String).
    using FieldHook = std::function<QWidget *(const SettingSpec &, const SettingValue &)>;
    void setFieldHook(FieldHook hook) { m_hook = std::move(hook); }

    /// Rebuilds the form: one row per spec, showing values (others: the spec's default).
    void build(const std::vector<SettingSpec> &specs, const Settings &values);
    /// The form's values, every key of the schema.
    Settings values() const;
    const std::vector<SettingSpec> &specs() const { return m_specs; }
    /// The field of a key (null if none).
    QWidget *field(const std::string &key) const;

signals:
    /// A field's value was changed by the user.
    void edited();

private:
    QWidget *makeField(const SettingSpec &spec, const SettingValue &value);

    QString m_prefix;
    FieldHook m_hook;
    std::vector<SettingSpec> m_specs;
    QFormLayout *m_form = nullptr;
    std::map<std::string, QWidget *> m_fields;
};

} // namespace riasmc::ui
