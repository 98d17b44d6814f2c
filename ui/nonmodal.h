#pragma once
// Dialogs that never stand between the operator and the E-STOP: every one is non-modal
// (the E-STOP button and every control stay reachable while it is open), deletes itself
// when closed, and reports the answer by a callback.
//
// Threading: GUI thread only.

#include <QString>
#include <functional>

class QMessageBox;
class QWidget;

namespace riasmc::ui {

/// A non-modal file dialog (not the platform's: it may be modal); done(path) when a file is
/// chosen. A save asks, non-modally, before it replaces a file.
void openFileDialog(QWidget *parent, const QString &title, const QString &folder,
                    const QString &filter, bool save, std::function<void(const QString &)> done);
/// A non-modal question: onYes() when the yes button is clicked. Returns the box (it deletes
/// itself when closed), so that its asker can close it when what it asks about has gone.
QMessageBox *confirm(QWidget *parent, const QString &title, const QString &text, const QString &yes,
                     std::function<void()> onYes);
/// A non-modal note with an OK button.
void showNote(QWidget *parent, const QString &title, const QString &text);

} // namespace riasmc::ui
