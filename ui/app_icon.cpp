#include "ui/app_icon.h"

#include <QPainter>
#include <QPainterPath>
#include <QPixmap>
#include <iterator>

namespace riasmc::ui {

namespace {

// Drawn on a 64 x 64 canvas, scaled to the pixmap size.
QPixmap drawIcon(int size)
{
    QPixmap pm(size, size);
    pm.fill(Qt::transparent);
    QPainter p(&pm);
    p.setRenderHint(QPainter::Antialiasing);
    p.scale(size / 64.0, size / 64.0);
    p.setPen(Qt::NoPen);
    p.setBrush(QColor(0x1f, 0x3a, 0x5f));
    p.drawRoundedRect(QRectF(2, 2, 60, 60), 12, 12);
    // Reference: a step, dashed orange.
    QPen ref(QColor(0xff, 0x9f, 0x1c), 3.0, Qt::DashLine, Qt::FlatCap);
    p.setPen(ref);
    const QPointF step[] = {{8, 46}, {20, 46}, {20, 22}, {56, 22}};
    p.drawPolyline(step, int(std::size(step)));
    // Response: overshoots once and settles onto the reference, white.
    QPainterPath y;
    y.moveTo(8, 46);
    y.lineTo(20, 46);
    y.cubicTo(24, 46, 25, 14, 31, 15);
    y.cubicTo(36, 16, 37, 25, 42, 24);
    y.cubicTo(46, 23, 48, 22, 56, 22);
    p.setPen(QPen(Qt::white, 4.0, Qt::SolidLine, Qt::RoundCap, Qt::RoundJoin));
    p.setBrush(Qt::NoBrush);
    p.drawPath(y);
    // The control input below: a green bar trace.
    p.setPen(QPen(QColor(0x5c, 0xd6, 0x7a), 3.0, Qt::SolidLine, Qt::RoundCap));
    const QPointF u[] = {{8, 55}, {20, 55}, {20, 50}, {26, 50}, {26, 53}, {56, 53}};
    p.drawPolyline(u, int(std::size(u)));
    return pm;
}

} // namespace

QIcon appIcon()
{
    QIcon icon;
    for (int s : {16, 24, 32, 48, 64, 128, 256})
        icon.addPixmap(drawIcon(s));
    return icon;
}

} // namespace riasmc::ui
