#pragma once
// The application icon, drawn with QPainter (the same design as
// resources/icons/riasmc-tuner.svg, which the .desktop file uses; Qt SVG is not a
// dependency): a step reference and the response that settles onto it.
//
// Threading: GUI thread (needs a QGuiApplication).

#include <QIcon>

namespace riasmc::ui {

QIcon appIcon();

} // namespace riasmc::ui
