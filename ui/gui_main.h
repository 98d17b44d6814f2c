#pragma once
// The GUI entry points of riasmc-tuner (app/main/main.cpp dispatches here):
//
//   riasmc-tuner [--gui] [--preset NAME|FILE.json]   the main window
//   riasmc-tuner --gui-available                     exit 0 if the GUI can start here
//   riasmc-tuner --screenshot FILE.png --duration S [--preset P] [--size WxH]
//       runs the preset (default sma-setpoint-500g) in the GUI for S seconds of simulated
//       time as fast as possible, saves the main window to FILE.png and exits (0 saved, 2 bad
//       usage, 3 the run faulted or the file could not be written). Without a display it
//       uses the offscreen platform; runs go to a temporary folder unless RIASMC_RUNS_DIR.
//
// Threading: main thread; creates the QApplication.

#include <QStringList>

namespace riasmc::ui {

/// True if args (without the program name) ask for the GUI: none, --gui, --gui-available,
/// --screenshot, or only GUI options (--preset).
bool isGuiCommand(const QStringList &args);
int guiMain(int argc, char **argv, const QStringList &args);

} // namespace riasmc::ui
