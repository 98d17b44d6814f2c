#include "app/plot_common.h"

#include "app/output_paths.h"

#include <QBuffer>
#include <QFont>
#include <QFontMetricsF>
#include <QImage>
#include <QPainter>
#include <QPainterPath>
#include <algorithm>
#include <cmath>

namespace riasmc::app {

const std::vector<QColor> &plotPalette()
{
    static const std::vector<QColor> palette{
        QColor(31, 119, 180),  QColor(255, 127, 14), QColor(44, 160, 44),   QColor(214, 39, 40),
        QColor(148, 103, 189), QColor(140, 86, 75),  QColor(227, 119, 194), QColor(90, 90, 90)};
    return palette;
}

double niceStep(double span, int target)
{
    if (!(span > 0.0) || !std::isfinite(span))
        return 1.0;
    const double raw = span / target;
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    const double norm = raw / mag;
    const double step = norm < 1.5 ? 1.0 : norm < 3.5 ? 2.0 : norm < 7.5 ? 5.0 : 10.0;
    return step * mag;
}

QString tickText(double v, double step)
{
    if (std::abs(v) < step * 1e-6)
        v = 0.0;
    const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
    if (std::abs(v) >= 1e5 || (std::abs(v) < 1e-3 && v != 0.0 && decimals > 4))
        return QString::number(v, 'g', 3);
    return QString::number(v, 'f', std::min(decimals, 6));
}

void drawPlotPanel(QPainter &p, const QRectF &area, const PlotPanel &panel,
                   const std::vector<Sample> &samples, double t0, double t1,
                   const QString &timeLabel)
{
    p.save();
    const QFont base = p.font();
    QFont small = base;
    small.setPointSizeF(base.pointSizeF() * 0.85);
    const QFontMetricsF fm(small);

    const double left = 90, right = 20, top = 34, bottom = 42;
    const QRectF plot(area.left() + left, area.top() + top, area.width() - left - right,
                      area.height() - top - bottom);

    // Y range over every finite value (and the limit lines).
    double lo = INFINITY, hi = -INFINITY;
    for (const PlotSeries &s : panel.series)
        for (const Sample &x : s.samples ? *s.samples : samples) {
            const double v = s.value(x);
            if (std::isfinite(v)) {
                lo = std::min(lo, v);
                hi = std::max(hi, v);
            }
        }
    for (const auto &h : panel.hLines)
        if (std::isfinite(h.first)) {
            lo = std::min(lo, h.first);
            hi = std::max(hi, h.first);
        }
    if (!std::isfinite(lo)) {
        lo = -1;
        hi = 1;
    }
    if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) {
        const double pad = std::max(std::abs(hi) * 0.1, 1e-6);
        lo -= pad;
        hi += pad;
    }
    const double margin = 0.06 * (hi - lo);
    lo -= margin;
    hi += margin;

    auto X = [&](double t) { return plot.left() + (t - t0) / (t1 - t0) * plot.width(); };
    auto Y = [&](double v) { return plot.bottom() - (v - lo) / (hi - lo) * plot.height(); };

    p.setFont(base);
    p.setPen(Qt::black);
    p.drawText(QRectF(area.left() + left, area.top() + 4, plot.width(), top - 8),
               Qt::AlignLeft | Qt::AlignVCenter, panel.title);

    // Grid and ticks.
    p.setFont(small);
    // About one tick per 30 px of height, 3..6 of them: small panels stay legible.
    const double ys = niceStep(hi - lo, std::clamp(static_cast<int>(plot.height() / 30.0), 3, 6));
    for (double v = std::ceil(lo / ys) * ys; v <= hi; v += ys) {
        const double y = Y(v);
        p.setPen(QPen(QColor(225, 225, 225), 1));
        p.drawLine(QPointF(plot.left(), y), QPointF(plot.right(), y));
        p.setPen(Qt::black);
        const QString text = tickText(v, ys);
        p.drawText(QRectF(plot.left() - 80, y - 8, 74, 16), Qt::AlignRight | Qt::AlignVCenter,
                   text);
    }
    const double xs = niceStep(t1 - t0, 10);
    for (double t = std::ceil(t0 / xs) * xs; t <= t1 + 1e-9; t += xs) {
        const double x = X(t);
        p.setPen(QPen(QColor(225, 225, 225), 1));
        p.drawLine(QPointF(x, plot.top()), QPointF(x, plot.bottom()));
        p.setPen(Qt::black);
        p.drawText(QRectF(x - 40, plot.bottom() + 3, 80, 16), Qt::AlignHCenter | Qt::AlignTop,
                   tickText(t, xs));
    }
    p.drawText(QRectF(plot.left(), plot.bottom() + 20, plot.width(), 18), Qt::AlignHCenter,
               timeLabel);
    p.save();
    p.translate(area.left() + 14, plot.center().y());
    p.rotate(-90);
    p.drawText(QRectF(-plot.height() / 2, -10, plot.height(), 20), Qt::AlignCenter, panel.yLabel);
    p.restore();

    // Curves, min/max decimated to the pixel width.
    p.setClipRect(plot);
    for (const auto &h : panel.hLines) {
        if (!std::isfinite(h.first))
            continue;
        p.setPen(QPen(QColor(180, 60, 60), 1, Qt::DashLine));
        p.drawLine(QPointF(plot.left(), Y(h.first)), QPointF(plot.right(), Y(h.first)));
    }
    const int columns = std::max(1, static_cast<int>(plot.width()));
    for (const PlotSeries &s : panel.series) {
        // One pixel column at a time: the line from the previous column to this one's first
        // value, then the column's min..max as a vertical stroke. Dense data (several samples
        // per column) is drawn as separate segments: one path through a long zigzag is
        // stroked as a single self-overlapping polygon, which takes seconds for a noisy
        // signal over a long run.
        QPainterPath path;
        std::vector<QLineF> lines;
        bool started = false, dense = false;
        int column = -1, inColumn = 0;
        double cmin = 0, cmax = 0, cfirst = 0, clast = 0, prevX = 0, prevY = 0;
        auto flush = [&]() {
            if (column < 0)
                return;
            const double x = plot.left() + column + 0.5;
            if (!started) {
                path.moveTo(x, Y(cfirst));
                started = true;
            } else {
                path.lineTo(x, Y(cfirst));
                lines.emplace_back(prevX, prevY, x, Y(cfirst));
            }
            path.lineTo(x, Y(cmin));
            path.lineTo(x, Y(cmax));
            path.lineTo(x, Y(clast));
            if (cmax > cmin)
                lines.emplace_back(x, Y(cmin), x, Y(cmax));
            dense = dense || inColumn > 1;
            prevX = x;
            prevY = Y(clast);
        };
        for (const Sample &x : s.samples ? *s.samples : samples) {
            const double v = s.value(x);
            if (!std::isfinite(v))
                continue;
            const int c =
                std::clamp(static_cast<int>((x.t - t0) / (t1 - t0) * columns), 0, columns - 1);
            if (c != column) {
                flush();
                column = c;
                inColumn = 1;
                cmin = cmax = cfirst = clast = v;
            } else {
                ++inColumn;
                cmin = std::min(cmin, v);
                cmax = std::max(cmax, v);
                clast = v;
            }
        }
        flush();
        p.setPen(QPen(s.color, 1.6, s.dashed && !dense ? Qt::DashLine : Qt::SolidLine));
        p.setBrush(Qt::NoBrush);
        if (dense)
            p.drawLines(lines.data(), static_cast<int>(lines.size()));
        else
            p.drawPath(path);
    }
    p.setClipping(false);
    p.setPen(QPen(Qt::black, 1));
    p.drawRect(plot);

    // Legend, top right inside the frame, on a white box so that curves do not hide it.
    double legendWidth = 0;
    for (const PlotSeries &s : panel.series)
        legendWidth += fm.horizontalAdvance(s.name) + 34;
    if (!panel.series.empty()) {
        p.setPen(QPen(QColor(200, 200, 200), 1));
        p.setBrush(QColor(255, 255, 255, 225));
        p.drawRect(QRectF(plot.right() - 8 - legendWidth, plot.top() + 3, legendWidth + 4, 18));
        p.setBrush(Qt::NoBrush);
    }
    double lx = plot.right() - 8;
    for (auto it = panel.series.rbegin(); it != panel.series.rend(); ++it) {
        const double w = fm.horizontalAdvance(it->name) + 34;
        lx -= w;
        p.setPen(QPen(it->color, 2, it->dashed ? Qt::DashLine : Qt::SolidLine));
        p.drawLine(QPointF(lx + 4, plot.top() + 12), QPointF(lx + 24, plot.top() + 12));
        p.setPen(Qt::black);
        p.drawText(QPointF(lx + 28, plot.top() + 16), it->name);
    }
    p.restore();
}

bool renderPlotPanels(const std::vector<PlotPanel> &panels, const std::vector<Sample> &samples,
                      double t0, double t1, const QString &title, const QString &timeUnit,
                      int width, int height, const QString &path, QString *error)
{
    QImage image(width, height, QImage::Format_ARGB32_Premultiplied);
    image.fill(Qt::white);
    QPainter p(&image);
    p.setRenderHint(QPainter::Antialiasing, true);
    QFont font = p.font();
    font.setPointSizeF(11);
    p.setFont(font);
    const double titleH = title.isEmpty() ? 0 : 36;
    if (!title.isEmpty()) {
        QFont tf = font;
        tf.setPointSizeF(14);
        tf.setBold(true);
        p.setFont(tf);
        p.drawText(QRectF(0, 6, width, titleH - 6), Qt::AlignCenter, title);
        p.setFont(font);
    }
    if (t1 <= t0)
        t1 = t0 + 1;
    double totalWeight = 0.0;
    for (const PlotPanel &panel : panels)
        totalWeight += panel.weight > 0.0 ? panel.weight : 1.0;
    const double unit = (height - titleH) / std::max(1.0, totalWeight);
    const QString timeLabel = QStringLiteral("time [") + timeUnit + QLatin1Char(']');
    double top = titleH;
    for (const PlotPanel &panel : panels) {
        const double h = unit * (panel.weight > 0.0 ? panel.weight : 1.0);
        drawPlotPanel(p, QRectF(0, top, width, h), panel, samples, t0, t1, timeLabel);
        top += h;
    }
    p.end();
    return savePng(image, path, error);
}

bool savePng(const QImage &image, const QString &path, QString *error)
{
    QByteArray png;
    QBuffer buffer(&png);
    if (!buffer.open(QIODevice::WriteOnly) || !image.save(&buffer, "PNG")) {
        if (error)
            *error = path + QStringLiteral(": the image could not be encoded as PNG");
        return false;
    }
    return writeOutputFile(path, png, error);
}

} // namespace riasmc::app
