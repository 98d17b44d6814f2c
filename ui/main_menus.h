#pragma once
// The main window's menus (File, Run, View, Help) and their shortcuts. Every action
// forwards to the window; none opens a modal dialog. Esc is not among them: the
// OperatorGuard takes it for the E-STOP in every focus state.
//
// Threading: GUI thread only.

namespace riasmc::ui {

class MainWindow;

void addMainMenus(MainWindow &window);

} // namespace riasmc::ui
