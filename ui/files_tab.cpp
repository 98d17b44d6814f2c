#include "ui/files_tab.h"

#include "app/engine/recorder.h"

#include <QFile>
#include <QFileInfo>
#include <QGridLayout>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QRegularExpression>
#include <QVBoxLayout>
#include <cmath>

namespace riasmc::ui {

namespace {

QString fmt(double v, int digits)
{
    return std::isfinite(v) ? QString::number(v, 'g', digits) : QStringLiteral("–");
}

/// "controller.epsilon" -> "ε" for the plot markers: the table row's short name.
QString shortKey(const ParamTable *table, const std::string &key)
{
    const std::string prefix = "controller.";
    const std::string rowKey =
        key.compare(0, prefix.size(), prefix) == 0 ? key.substr(prefix.size()) : key;
    const int row = table ? table->find(rowKey) : -1;
    if (row >= 0)
        return QString::fromStdString(table->spec(row).shortName());
    return QString::fromStdString(key).section(QLatin1Char('.'), -1);
}

} // namespace

EventView describeEvent(const EngineEvent &ev)
{
    EventView v;
    // k < 0: before the run (an E-STOP while no run was on; the log showed it then).
    const bool before = ev.k < 0;
    const QString where =
        before ? QString() : QStringLiteral("t = %1 s, k = %2: ").arg(fmt(ev.t, 6)).arg(ev.k);
    // An event with a marker on the plots: its label, colour and line in the log.
    auto marked = [&](const QString &label, const QColor &colour, const QString &line) {
        v.label = before ? QString() : label;
        v.colour = colour;
        v.line = where + line +
                 (before ? QStringLiteral(" — ") + QString::fromUtf8(ev.text) : QString());
    };
    switch (ev.kind) {
    case EngineEvent::Kind::ParamsApplied:
    case EngineEvent::Kind::ParamsRefused: {
        const auto changes = Recorder::diffParams(ev);
        QStringList keys, details;
        for (const auto &c : changes) {
            keys << shortKey(ev.table, c[0]);
            details << QString::fromStdString(c[0] + " " + c[1] + " → " + c[2]);
        }
        const bool applied = ev.kind == EngineEvent::Kind::ParamsApplied;
        v.line =
            where + (applied ? QObject::tr("applied ") : QObject::tr("refused ")) +
            (details.isEmpty() ? QObject::tr("(no change)") : details.join(QStringLiteral("; ")));
        if (!applied && ev.text[0])
            v.line += QStringLiteral(" — ") + QString::fromUtf8(ev.text);
        if (applied) {
            v.label = keys.size() <= 2 ? keys.join(QStringLiteral(", ")) + QObject::tr(" applied")
                                       : QObject::tr("%1 parameters applied").arg(keys.size());
            v.colour = QColor(27, 127, 55);
        }
        break;
    }
    case EngineEvent::Kind::EStop:
        marked(QObject::tr("E-STOP"), QColor(198, 40, 40),
               QObject::tr("E-STOP latched (safe output)"));
        break;
    case EngineEvent::Kind::EStopReset:
        marked(QObject::tr("E-STOP reset"), QColor(230, 120, 0),
               QObject::tr("E-STOP reset (the output stays safe until Resume or Stop)"));
        break;
    case EngineEvent::Kind::Resumed:
        marked(QObject::tr("resumed"), QColor(27, 127, 55),
               QObject::tr("resumed: the controller drives the output again"));
        break;
    case EngineEvent::Kind::RunEnd:
        v.line = where + QString::fromUtf8(ev.text);
        break;
    case EngineEvent::Kind::EstimatorReset:
        marked(QObject::tr("estimator reset"), QColor(90, 60, 160), QObject::tr("estimator reset"));
        break;
    case EngineEvent::Kind::Fault:
        marked(QObject::tr("fault"), QColor(198, 40, 40),
               QObject::tr("fault: %1").arg(QString::fromUtf8(ev.text)));
        break;
    case EngineEvent::Kind::Info:
        v.line = where + QString::fromUtf8(ev.text);
        break;
    }
    return v;
}

bool exportRunFiles(const QString &csvPath, const QString &path, QString *error)
{
    auto copy = [&](const QString &from, const QString &to) {
        if (QFileInfo(to).absoluteFilePath() == QFileInfo(from).absoluteFilePath())
            return true;
        QFile::remove(to);
        if (!QFile::copy(from, to)) {
            if (error)
                *error = QObject::tr("Export CSV: cannot copy %1 to %2").arg(from, to);
            return false;
        }
        return true;
    };
    if (!copy(csvPath, path))
        return false;
    for (const char *sidecar : {".events.csv", ".meta.json"}) {
        const QString from =
            QString::fromStdString(Recorder::sidecarPath(csvPath.toStdString(), sidecar));
        const QString to =
            QString::fromStdString(Recorder::sidecarPath(path.toStdString(), sidecar));
        if (QFile::exists(from) && !copy(from, to))
            return false;
    }
    return true;
}

QString overlayName(const QString &path)
{
    QString name = QFileInfo(path).completeBaseName();
    static const QRegularExpression recorded(
        QStringLiteral("^\\d{8}-(\\d{2})(\\d{2})(\\d{2})-\\d{3}_(.+)$"));
    if (const QRegularExpressionMatch m = recorded.match(name); m.hasMatch())
        name = QStringLiteral("%1 %2:%3:%4")
                   .arg(m.captured(4), m.captured(1), m.captured(2), m.captured(3));
    return name;
}

FilesTab::FilesTab(QWidget *parent) : QWidget(parent)
{
    m_eventList = new QListWidget;
    m_eventList->setObjectName(QStringLiteral("eventLog"));
    m_filesLabel = new QLabel;
    m_filesLabel->setWordWrap(true);
    m_filesLabel->setTextInteractionFlags(Qt::TextSelectableByMouse);
    auto *filesLayout = new QVBoxLayout(this);
    auto *fileButtons = new QGridLayout;
    auto addFileButton = [&](const QString &text, const char *name, int row, int column,
                             void (FilesTab::*signal)()) {
        auto *b = new QPushButton(text);
        b->setObjectName(QLatin1String(name));
        fileButtons->addWidget(b, row, column);
        connect(b, &QPushButton::clicked, this, signal);
    };
    addFileButton(tr("Export CSV…"), "exportCsv", 0, 0, &FilesTab::exportRequested);
    addFileButton(tr("Plots to PNG…"), "savePng", 0, 1, &FilesTab::savePngRequested);
    addFileButton(tr("Overlay a run…"), "openOverlay", 1, 0, &FilesTab::overlayRequested);
    addFileButton(tr("Clear overlays"), "clearOverlays", 1, 1, &FilesTab::clearOverlaysRequested);
    filesLayout->addLayout(fileButtons);
    filesLayout->addWidget(m_filesLabel);
    filesLayout->addWidget(new QLabel(tr("Event log of the run (also in its .events.csv):")));
    m_noEvents = new QLabel(tr("No events: applied parameters, E-STOPs, estimator resets "
                               "and faults are listed here as they happen."));
    m_noEvents->setObjectName(QStringLiteral("eventLogEmpty"));
    m_noEvents->setWordWrap(true);
    m_noEvents->setStyleSheet(QStringLiteral("color: #555;"));
    filesLayout->addWidget(m_noEvents);
    filesLayout->addWidget(m_eventList, 1);
}

void FilesTab::showFiles(const QString &runsFolder, const QString &runCsv)
{
    m_filesLabel->setText(tr("Runs folder: %1\nThis run: %2")
                              .arg(runsFolder, runCsv.isEmpty() ? tr("(none yet)") : runCsv));
}

void FilesTab::addLine(const QString &line)
{
    m_eventList->addItem(line);
    m_noEvents->hide();
}

void FilesTab::clearLog()
{
    m_eventList->clear();
    m_noEvents->show();
}

void FilesTab::scrollToEnd()
{
    m_eventList->scrollToBottom();
}

} // namespace riasmc::ui
