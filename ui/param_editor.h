#pragma once
// The parameter editor of the RIASMC controller (riasmc-algorithm.md, "Parameters and their
// valid ranges"): orders na, nb; ε; χ̄; Γ both as coefficients [1, γ1, ..] and as poles
// (the roots of zⁿ Γ(z⁻¹)), kept in sync, with the roots and the stability shown; θ̂(0),
// σ̂(0), r(0); online (Diophantine) or fixed weights with the fixed P̂ and Q̂′; and the input
// limits u_min, u_max.
//
// Every edit is parsed and validated at once (riasmc::validate, the same check the engine
// makes): a refused value is named with the reason in the message line, its field turns
// red and Apply is disabled. Apply emits applyRequested() with the edited set (the owner
// sends it to the running loop, or keeps it for the next start); Revert puts the fields back
// to the applied set.
//
// Γ from poles: Γ(z⁻¹) = Π (1 − p_i z⁻¹); complex poles are written a+bi and must come
// with their conjugates (Γ has real coefficients).
//
// Threading: GUI thread only.

#include "core/params.h"

#include <QString>
#include <QWidget>
#include <complex>
#include <optional>
#include <vector>

class QComboBox;
class QLabel;
class QLineEdit;
class QPushButton;
class QSpinBox;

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
    explicit ParamEditor(QWidget *parent = nullptr);

    /// Shows params as the applied set (fields, baseline for Revert).
    void setParams(const RiasmcParams &params);
    const RiasmcParams &applied() const { return m_applied; }
    /// Puts params into the fields as an edit, not applied (the tuning tab's "Load into
    /// editor", undo): it reaches the run only through Apply.
    void loadEdit(const RiasmcParams &params);
    /// The edited set if every field parses and it validates.
    std::optional<RiasmcParams> edited() const { return m_edited; }
    /// Why the edited set is refused (empty when valid).
    QString reason() const { return m_reason; }
    bool canApply() const;
    /// After the owner accepted the edited set: it becomes the applied one.
    void markApplied(const RiasmcParams &params);
    /// The owner refused it (e.g. the loop refused): show why, keep the applied set.
    void showRefusal(const QString &message);
    /// "live": Apply reaches the running loop; otherwise it is kept for the next start.
    void setLive(bool live);
    /// Whether the controller of the preset is RIASMC at all (flc/pid: nothing to edit).
    void setEditable(bool editable, const QString &why = QString());
    /// Why a field is disabled (empty: it is used and editable), e.g. Γ with fixed weights.
    QString unusedReason(const QWidget *field) const;

public slots:
    void apply();
    void revert();

signals:
    void applyRequested(const riasmc::RiasmcParams &params);

private:
    void revalidate();
    void onGammaCoefficientsEdited();
    void onGammaPolesEdited();
    void showRoots(const Poly &gamma);
    void writeFields(const RiasmcParams &p);
    void markField(QWidget *field, bool bad);
    /// Enables only what the chosen weights use: Γ for online weights, P̂ and Q̂′ for fixed.
    void updateUsage();

    RiasmcParams m_applied;
    std::optional<RiasmcParams> m_edited;
    QString m_reason;
    bool m_live = false;
    bool m_editable = true;

    QSpinBox *m_na, *m_nb;
    QLineEdit *m_epsilon, *m_chiBar, *m_gammaCoefficients, *m_gammaPoles, *m_theta0, *m_sigma0,
        *m_r0, *m_pFixed, *m_qFixed, *m_uMin, *m_uMax;
    QComboBox *m_weights;
    QLabel *m_roots, *m_message, *m_target, *m_usage;
    QPushButton *m_applyButton, *m_revertButton;
    QString m_polesError; ///< the poles field does not parse / is not real
};

} // namespace riasmc::ui
