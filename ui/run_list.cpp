#include "ui/run_list.h"

#include "app/engine/recorder.h"

#include <QDialog>
#include <QDialogButtonBox>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QVBoxLayout>
#include <algorithm>

namespace riasmc::ui {

QString RecordedRun::label() const
{
    QStringList parts;
    parts << (start.isValid() ? start.toLocalTime().toString(QStringLiteral("yyyy-MM-dd HH:mm:ss"))
                              : QFileInfo(csvPath).completeBaseName());
    for (const QString &p : {preset, controller, device})
        if (!p.isEmpty())
            parts << p;
    return parts.join(QStringLiteral(" · "));
}

RecordedRun recordedRun(const QString &csvPath)
{
    RecordedRun run;
    run.csvPath = csvPath;
    const QString meta =
        QString::fromStdString(Recorder::sidecarPath(csvPath.toStdString(), ".meta.json"));
    QFile f(QFile::exists(meta) ? meta : meta + QStringLiteral(".part"));
    if (f.size() > (1 << 20) || !f.open(QIODevice::ReadOnly))
        return run;
    const QJsonObject o = QJsonDocument::fromJson(f.readAll()).object();
    run.start =
        QDateTime::fromString(o.value(QStringLiteral("start_time")).toString(), Qt::ISODateWithMs);
    run.preset = QFileInfo(o.value(QStringLiteral("preset")).toString()).fileName();
    run.controller = o.value(QStringLiteral("controller")).toString();
    run.device =
        o.value(QStringLiteral("device")).toObject().value(QStringLiteral("type")).toString();
    return run;
}

QList<RecordedRun> recordedRuns(const QString &folder)
{
    QList<RecordedRun> runs;
    const QFileInfoList files =
        QDir(folder).entryInfoList({QStringLiteral("*.csv")}, QDir::Files | QDir::Readable);
    for (const QFileInfo &fi : files)
        if (!fi.fileName().endsWith(QLatin1String(".events.csv")))
            runs << recordedRun(fi.absoluteFilePath());
    std::sort(runs.begin(), runs.end(), [](const RecordedRun &a, const RecordedRun &b) {
        if (a.start.isValid() != b.start.isValid())
            return a.start.isValid();
        if (a.start != b.start)
            return a.start > b.start;
        return a.csvPath > b.csvPath; // the file names start with their time
    });
    return runs;
}

void openRunDialog(QWidget *parent, const QString &folder,
                   std::function<void(const QString &)> done, std::function<void()> other)
{
    auto *d = new QDialog(parent);
    d->setObjectName(QStringLiteral("runDialog"));
    d->setWindowTitle(QObject::tr("Overlay a previous run"));
    d->setWindowModality(Qt::NonModal);
    d->setAttribute(Qt::WA_DeleteOnClose);
    auto *layout = new QVBoxLayout(d);
    auto *where = new QLabel(QObject::tr("Runs recorded in %1 (newest first): started, preset, "
                                         "controller, device")
                                 .arg(QDir::toNativeSeparators(folder)));
    where->setWordWrap(true);
    layout->addWidget(where);
    auto *list = new QListWidget;
    list->setObjectName(QStringLiteral("runList"));
    list->setTextElideMode(Qt::ElideNone); // whole names; a long one scrolls
    list->setHorizontalScrollBarPolicy(Qt::ScrollBarAsNeeded);
    int widest = 0;
    for (const RecordedRun &run : recordedRuns(folder)) {
        auto *item = new QListWidgetItem(run.label(), list);
        item->setData(Qt::UserRole, run.csvPath);
        item->setToolTip(QDir::toNativeSeparators(run.csvPath));
        widest = std::max(widest, list->fontMetrics().horizontalAdvance(run.label()));
    }
    if (list->count() == 0) {
        auto *none = new QListWidgetItem(QObject::tr("(no runs recorded here yet)"), list);
        none->setFlags(Qt::NoItemFlags);
    } else {
        list->setCurrentRow(0);
    }
    list->setMinimumWidth(std::min(widest + 48, 900));
    layout->addWidget(list, 1);
    auto *buttons = new QDialogButtonBox;
    QPushButton *overlay = buttons->addButton(QObject::tr("Overlay"), QDialogButtonBox::AcceptRole);
    overlay->setObjectName(QStringLiteral("overlayRun"));
    overlay->setEnabled(list->currentItem() && (list->currentItem()->flags() & Qt::ItemIsEnabled));
    QPushButton *browse =
        buttons->addButton(QObject::tr("Other file…"), QDialogButtonBox::ActionRole);
    browse->setObjectName(QStringLiteral("overlayOtherFile"));
    buttons->addButton(QDialogButtonBox::Close);
    layout->addWidget(buttons);
    auto chosen = [d, list, done] {
        const QListWidgetItem *item = list->currentItem();
        if (!item || !(item->flags() & Qt::ItemIsEnabled))
            return;
        const QString csv = item->data(Qt::UserRole).toString();
        d->close();
        done(csv);
    };
    QObject::connect(overlay, &QPushButton::clicked, d, chosen);
    QObject::connect(list, &QListWidget::itemDoubleClicked, d, chosen);
    QObject::connect(browse, &QPushButton::clicked, d, [d, other] {
        d->close();
        other();
    });
    QObject::connect(buttons, &QDialogButtonBox::rejected, d, &QDialog::close);
    d->resize(std::min(widest + 80, 940), 360);
    d->show();
}

} // namespace riasmc::ui
