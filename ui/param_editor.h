#pragma once
// The parameter editor of a controller, built from its parameter table (core/param_table.h):
// one field per row, labelled, with the row's help, unit and range as its tooltip. An integer
// row is a spin box, a number or a list a text field, a choice a combo box; a polynomial row
// (the RIASMC's Γ) is edited both as coefficients [1, γ1, ..] and as poles (the roots of
// zⁿ Γ(z⁻¹)), kept in sync, with the roots and the stability shown. A row the chosen mode
// does not use (the RIASMC's weights: Γ with fixed weights, P̂ and Q̂′ with online ones) is
// greyed, with the reason as its tooltip.
//
// Every edit is parsed and validated at once (ParamTable::validate, the same check the
// engine makes): a refused value is named with the reason in the message line, its field
// turns red and Apply is disabled. Apply emits applyRequested() with the edited set (the
// owner sends it to the running loop, or keeps it for the next start); Revert puts the
// fields back to the applied set.
//
// Widget names: a row of the RIASMC's table is named after its key in camel case ("chiBar";
// a polynomial row: "gammaCoefficients", "gammaPoles", "gammaRoots"); a row of another table
// "<table>_<key>" ("pid_kp", "pid_u_min"), and so are its buttons ("pid_applyParams").
//
// Γ from poles: Γ(z⁻¹) = Π (1 − p_i z⁻¹); complex poles are written a+bi and must come
// with their conjugates (Γ has real coefficients).
//
// Threading: GUI thread only.

#include "core/param_table.h"

#include <QHash>
#include <QJsonObject>
#include <QString>
#include <QWidget>
#include <complex>
#include <optional>
#include <vector>

class QFormLayout;
class QLabel;
class QLineEdit;
class QPushButton;
class QScrollArea;

namespace riasmc::ui {

/// "1, -0.8, 0.16" or "[1 -0.8 0.16]" -> numbers; false with a reason naming the bad entry.
bool parseNumberList(const QString &text, std::vector<double> &out, QString *why);
/// "0.4, 0.3+0.2i, 0.3-0.2i" -> complex numbers; false with a reason.
bool parseComplexList(const QString &text, std::vector<std::complex<double>> &out, QString *why);
/// Γ = Π (1 − p_i z⁻¹) from its poles (real coefficients; conjugate pairs required).
bool polyFromPoles(const std::vector<std::complex<double>> &poles, Poly &out, QString *why);
QString formatList(const Poly &p);
QString formatComplexList(const std::vector<std::complex<double>> &roots);

class ParamEditor : public QWidget
{
    Q_OBJECT
public:
    /// An editor of the RIASMC's table, at its defaults.
    explicit ParamEditor(QWidget *parent = nullptr);

    /// Builds the form for table (its defaults as the applied set).
    void setTable(const ParamTable &table);
    const ParamTable &table() const { return *m_table; }
    /// Shows values as the applied set (fields, baseline for Revert).
    void setValues(const ParamValues &values);
    /// The form of controller.type's table with the values of a preset's controller section
    /// (missing keys: the defaults) as the applied set; false with why if a key is refused.
    bool setController(const QString &type, const QJsonObject &controller, QString *why = nullptr);
    /// Puts values into the fields as edits, not applied (Apply or Revert decide).
    void loadValues(const ParamValues &values);
    /// The same from a controller section (keys missing: the applied values); false with
    /// why if a key is refused.
    bool loadJson(const QJsonObject &controller, QString *why = nullptr);
    const ParamValues &appliedValues() const { return m_applied; }
    /// The edited set if every field parses and it validates.
    std::optional<ParamValues> editedValues() const { return m_edited; }

    /// The RIASMC's view (the editor shows the RIASMC's table).
    void setParams(const RiasmcParams &params);
    RiasmcParams applied() const;
    std::optional<RiasmcParams> edited() const;
    void markApplied(const RiasmcParams &params);

    /// Why the edited set is refused (empty when valid).
    QString reason() const { return m_reason; }
    bool canApply() const;
    /// After the owner accepted the edited set: it becomes the applied one.
    void markApplied(const ParamValues &values);
    /// The owner refused it (e.g. the loop refused): show why, keep the applied set.
    void showRefusal(const QString &message);
    /// "live": Apply reaches the running loop; otherwise it is kept for the next start.
    void setLive(bool live);
    /// Whether the table applies at all (another controller chosen: nothing to edit here).
    void setEditable(bool editable, const QString &why = QString());
    /// Why a field is disabled (empty: it is used and editable), e.g. Γ with fixed weights.
    QString unusedReason(const QWidget *field) const;
    /// The field of a row ("epsilon"; a polynomial row: its coefficients), or nullptr.
    QWidget *field(const QString &key) const;

public slots:
    void apply();
    void revert();

signals:
    void applyRequested(const riasmc::ParamValues &values);

private:
    struct Row
    {
        QWidget *field = nullptr;       ///< spin box, line edit (coefficients) or combo box
        QLineEdit *poles = nullptr;     ///< polynomial rows
        QLabel *roots = nullptr;        ///< polynomial rows
        QPushButton *useMode = nullptr; ///< "Use online weights" while the mode leaves it unused
        QString polesError;             ///< the poles field does not parse / is not real
    };
    void buildForm();
    void revalidate();
    void onCoefficientsEdited(int row);
    void onPolesEdited(int row);
    void showRoots(const Row &row, const Poly &p);
    /// Chooses the mode that uses row i (its roots label's link).
    void useModeOf(int i);
    void writeFields(const ParamValues &values);
    void markField(QWidget *field, bool bad);
    /// Enables only the rows the chosen mode uses; says so in the usage line.
    void updateUsage();
    /// The mode the fields show (the mode row's combo box), as ParamTable::mode would.
    ParamValues modeProbe() const;
    QString widgetName(const std::string &key) const;
    int rowOf(const QWidget *field) const;

    const ParamTable *m_table = nullptr;
    std::vector<Row> m_rows;
    ParamValues m_applied;
    std::optional<ParamValues> m_edited;
    QString m_reason;
    bool m_live = false;
    bool m_editable = true;

    QScrollArea *m_scroll;
    QLabel *m_message, *m_target, *m_usage;
    QPushButton *m_applyButton, *m_revertButton;
};

} // namespace riasmc::ui

Q_DECLARE_METATYPE(riasmc::ParamValues)
