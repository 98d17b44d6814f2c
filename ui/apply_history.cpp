#include "ui/apply_history.h"

#include "ui/named_widget.h"

#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QVBoxLayout>

namespace riasmc::ui {

QString paramsChange(const ParamValues &before, const ParamValues &after)
{
    QStringList parts;
    for (const auto &c : riasmcParamTable().diff(before, after))
        parts << QString::fromStdString(c[0] + " " + c[1] + " → " + c[2]);
    return parts.join(QStringLiteral("; "));
}

ApplyHistory::ApplyHistory(QWidget *parent) : QWidget(parent)
{
    m_list = new QListWidget;
    m_list->setObjectName(QStringLiteral("applyHistoryList"));
    m_list->setMinimumHeight(90);
    m_list->setWordWrap(true);
    m_undo = namedButton("applyHistoryUndo", tr("Undo"),
                         tr("Put the set applied before the current one into the parameter "
                            "editor (press Apply there to apply it)"));
    m_loadSelected = namedButton("applyHistoryLoad", tr("Load selected"),
                                 tr("Put the selected set into the parameter editor (press Apply "
                                    "there to apply it)"));
    auto *buttons = new QHBoxLayout;
    buttons->addWidget(m_undo);
    buttons->addWidget(m_loadSelected);
    buttons->addStretch(1);
    auto *layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->addWidget(new QLabel(tr("<b>Applied parameter sets</b> (newest first)")));
    layout->addWidget(m_list, 1);
    layout->addLayout(buttons);
    connect(m_undo, &QPushButton::clicked, this, &ApplyHistory::undo);
    connect(m_loadSelected, &QPushButton::clicked, this, [this] {
        const int row = m_list->currentRow();
        if (row < 0)
            return;
        const int i = count() - 1 - row;
        m_pendingUndo = -1;
        emit loadRequested(params(i), tr("history entry %1").arg(i + 1));
    });
    connect(m_list, &QListWidget::currentRowChanged, this, [this] { refresh(); });
    refresh();
}

void ApplyHistory::record(const ParamValues &before, const ParamValues &after,
                          const QString &source)
{
    if (m_entries.empty()) // the set the session started from: what the first undo goes to
        m_entries.push_back(
            Entry{QDateTime::currentDateTime(), before, tr("before the first Apply"), QString()});
    const QString change = paramsChange(before, after);
    if (m_pendingUndo >= 0 && after == params(m_pendingUndo)) {
        m_entries.push_back(Entry{QDateTime::currentDateTime(), after,
                                  tr("undo (back to entry %1)").arg(m_pendingUndo + 1), change});
        m_current = m_pendingUndo;
    } else {
        m_entries.push_back(Entry{QDateTime::currentDateTime(), after,
                                  source.isEmpty() ? tr("editor") : source, change});
        m_current = count() - 1;
    }
    m_pendingUndo = -1;
    refresh();
}

void ApplyHistory::undo()
{
    if (!canUndo())
        return;
    m_pendingUndo = m_current - 1;
    emit loadRequested(params(m_pendingUndo), tr("undo: entry %1").arg(m_pendingUndo + 1));
}

void ApplyHistory::clear()
{
    m_entries.clear();
    m_current = -1;
    m_pendingUndo = -1;
    refresh();
}

QString ApplyHistory::text(int i) const
{
    const Entry &e = m_entries[static_cast<std::size_t>(i)];
    QString t = QStringLiteral("%1. %2  %3")
                    .arg(i + 1)
                    .arg(e.time.toString(QStringLiteral("HH:mm:ss")), e.source);
    if (!e.change.isEmpty())
        t += QStringLiteral(": ") + e.change;
    return t;
}

void ApplyHistory::refresh()
{
    const int selected = m_list->currentRow();
    {
        const QSignalBlocker block(m_list);
        m_list->clear();
        for (int i = count() - 1; i >= 0; --i) {
            m_list->addItem(text(i));
            if (i == m_current) {
                QFont f = m_list->item(m_list->count() - 1)->font();
                f.setBold(true);
                m_list->item(m_list->count() - 1)->setFont(f);
            }
        }
        if (selected >= 0 && selected < m_list->count())
            m_list->setCurrentRow(selected);
    }
    m_undo->setEnabled(canUndo());
    m_loadSelected->setEnabled(m_list->currentRow() >= 0);
}

} // namespace riasmc::ui
