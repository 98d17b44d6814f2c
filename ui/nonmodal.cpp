#include "ui/nonmodal.h"

#include <QFileDialog>
#include <QFileInfo>
#include <QMessageBox>
#include <QPushButton>
#include <QRegularExpression>

namespace riasmc::ui {

void openFileDialog(QWidget *parent, const QString &title, const QString &folder,
                    const QString &filter, bool save, std::function<void(const QString &)> done)
{
    auto *d = new QFileDialog(parent, title, folder, filter);
    d->setObjectName(QStringLiteral("fileDialog"));
    d->setOption(QFileDialog::DontUseNativeDialog); // a platform dialog may be modal
    // Its overwrite question would be a modal message box: asked here, non-modally.
    d->setOption(QFileDialog::DontConfirmOverwrite);
    d->setAcceptMode(save ? QFileDialog::AcceptSave : QFileDialog::AcceptOpen);
    d->setFileMode(save ? QFileDialog::AnyFile : QFileDialog::ExistingFile);
    // A name typed without its suffix gets the filter's ("mine" -> mine.json).
    static const QRegularExpression suffix(QStringLiteral("\\*\\.(\\w+)"));
    if (const QRegularExpressionMatch m = suffix.match(filter); save && m.hasMatch())
        d->setDefaultSuffix(m.captured(1));
    d->setWindowModality(Qt::NonModal);
    d->setAttribute(Qt::WA_DeleteOnClose);
    QObject::connect(d, &QFileDialog::fileSelected, parent,
                     [parent, save, done](const QString &path) {
                         if (path.isEmpty())
                             return;
                         if (save && QFileInfo::exists(path))
                             confirm(parent, QObject::tr("Replace file"),
                                     QObject::tr("%1 exists. Replace it?").arg(path),
                                     QObject::tr("Replace"), [done, path] { done(path); });
                         else
                             done(path);
                     });
    d->show();
}

QMessageBox *confirm(QWidget *parent, const QString &title, const QString &text, const QString &yes,
                     std::function<void()> onYes)
{
    auto *box = new QMessageBox(QMessageBox::Question, title, text, QMessageBox::Cancel, parent);
    box->setObjectName(QStringLiteral("confirmBox"));
    QPushButton *ok = box->addButton(yes, QMessageBox::AcceptRole);
    box->setDefaultButton(QMessageBox::Cancel);
    box->setWindowModality(Qt::NonModal);
    box->setAttribute(Qt::WA_DeleteOnClose);
    QObject::connect(box, &QMessageBox::buttonClicked, parent, [ok, onYes](QAbstractButton *b) {
        if (b == ok)
            onYes();
    });
    box->show();
    return box;
}

void showNote(QWidget *parent, const QString &title, const QString &text)
{
    auto *box = new QMessageBox(QMessageBox::Information, title, text, QMessageBox::Ok, parent);
    box->setObjectName(QStringLiteral("noteBox"));
    box->setWindowModality(Qt::NonModal);
    box->setAttribute(Qt::WA_DeleteOnClose);
    box->show();
}

} // namespace riasmc::ui
