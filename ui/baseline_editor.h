#pragma once
// The parameters of the baseline controllers (PID and FLC, sma-plant.md) as a form: each
// field is one key of the preset's controller.pid or controller.flc section (the keys the
// preset schema knows), shown with the value the run would use (the preset's, or the
// default). The values are typed (no wheel, no steps) and taken at the next Start; they are
// validated there with the preset's own checks, whose message names the key.
//
// Threading: GUI thread only.

#include <QJsonObject>
#include <QString>
#include <QWidget>
#include <map>

class QFormLayout;
class QLabel;
class QLineEdit;

namespace riasmc::ui {

class BaselineEditor : public QWidget
{
    Q_OBJECT
public:
    explicit BaselineEditor(QWidget *parent = nullptr);

    /// Fills the form for controller type "pid" or "flc" from the controller section (and
    /// the defaults); any other type: an empty form.
    void setController(const QString &type, const QJsonObject &controller);
    QString type() const { return m_type; }
    /// The controller section with the form's values written in; false with why (the key and
    /// the text) when a field is not a number.
    bool apply(QJsonObject &controller, QString *why) const;

private:
    QString m_type;
    QFormLayout *m_form;
    QLabel *m_title;
    std::map<QString, QLineEdit *> m_fields; ///< "pid.kp" -> field
};

} // namespace riasmc::ui
