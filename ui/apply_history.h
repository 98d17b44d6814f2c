#pragma once
// The history of the RIASMC parameter sets (rows of its parameter table) applied in this session,
// newest at the top: each entry its time, where it came from (the editor, a tuned evaluation, an
// undo) and what it changed. Undo puts the set applied before the current one into the parameter
// editor as an edit (nothing reaches a run without the editor's Apply); applied, it becomes an
// "undo" entry, and the next Undo goes one further back. "Load selected" puts any entry's set into
// the editor the same way.
//
// Threading: GUI thread only.

#include "core/param_table.h"
#include "ui/param_editor.h" // Q_DECLARE_METATYPE(ParamValues), for the signal

#include <QDateTime>
#include <QString>
#include <QWidget>
#include <vector>

class QListWidget;
class QPushButton;

namespace riasmc::ui {

class ApplyHistory : public QWidget
{
    Q_OBJECT
public:
    explicit ApplyHistory(QWidget *parent = nullptr);

    /// A set was applied (after replaced before); source says from where ("" : the editor).
    void record(const ParamValues &before, const ParamValues &after,
                const QString &source = QString());
    int count() const { return static_cast<int>(m_entries.size()); }
    /// The set of entry i (0: the oldest).
    const ParamValues &params(int i) const { return m_entries[static_cast<std::size_t>(i)].params; }
    QString text(int i) const;
    /// The entry now applied (the last one, or the one an undo went back to).
    int current() const { return m_current; }
    bool canUndo() const { return m_current > 0; }
    void clear();

public slots:
    /// Loads the set before the current one into the editor (loadRequested).
    void undo();

signals:
    void loadRequested(const riasmc::ParamValues &params, const QString &what);

private:
    struct Entry
    {
        QDateTime time;
        ParamValues params;
        QString source, change;
    };
    void refresh();

    std::vector<Entry> m_entries;
    int m_current = -1;
    int m_pendingUndo = -1; ///< the entry an undo loaded, until it is applied
    QListWidget *m_list;
    QPushButton *m_undo, *m_loadSelected;
};

/// "controller.epsilon 1.5 → 0.3; ..." between two RIASMC sets (empty: no change).
QString paramsChange(const ParamValues &before, const ParamValues &after);

} // namespace riasmc::ui
