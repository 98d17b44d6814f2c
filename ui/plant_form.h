#pragma once
// The simulated plant's settings as a form (the "plant" section of a preset), built from the
// plant's own schema (core/plant_schema.h) by the GUI's one form builder (ui/settings_form.h),
// the same as the device backends' settings: the plant type, then its scalar settings with
// units, ranges and help. The disturbance schedules (load events, force pulses, the lateral
// disturbance) belong to the chosen scenario: they are listed read-only and carried through
// unchanged.
//
// plant() gives the section back: the keys the given section had and those the user set to
// other than their default (a value left at its default is not written, so the preset's
// "modified" check sees only real changes); keys the schema does not know are carried
// through too, for the plant factory to refuse with its message at Connect.
//
// Threading: GUI thread only.

#include <QJsonObject>
#include <QWidget>

class QLabel;

namespace riasmc::ui {

class SettingsForm;

class PlantForm : public QWidget
{
    Q_OBJECT
public:
    explicit PlantForm(QWidget *parent = nullptr);

    /// Shows a plant section (an empty object: the default plant).
    void setPlant(const QJsonObject &plant);
    /// No plant (a backend without one): no fields.
    void clear();
    /// The section as edited.
    QJsonObject plant() const;
    SettingsForm *form() const { return m_form; }

signals:
    void edited();

private:
    void rebuild(const QString &type, const QJsonObject &values);
    void showSchedules();

    QJsonObject m_given; ///< the section as set (its schedules and unknown keys)
    QString m_type;
    SettingsForm *m_form;
    QLabel *m_schedules;
};

} // namespace riasmc::ui
