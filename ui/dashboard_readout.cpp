// The dashboard's read-out (the latest or the cursor's values above the plots, fitted to the
// width) and the plots saved as a PNG with header lines and text chunks.
#include "app/plot_common.h"
#include "ui/dashboard.h"
#include "ui/dashboard_parts.h"

#include <QChart>
#include <QCheckBox>
#include <QImage>
#include <QLabel>
#include <QPainter>
#include <algorithm>
#include <cmath>

namespace riasmc::ui {

using namespace dashboard_parts;

QString Dashboard::cursorText() const
{
    QString plain = m_readout->text();
    return plain.remove(QStringLiteral("<b>")).remove(QStringLiteral("</b>"));
}

void Dashboard::updateReadout()
{
    // The live run's data, else (before a run) the first overlaid run's.
    const SeriesStore *src = &m_store;
    QString from;
    if (m_store.empty()) {
        for (const Overlay &o : m_overlays)
            if (!o.store->empty()) {
                src = o.store.get();
                from = tr("overlay %1: ").arg(o.name);
                break;
            }
    }
    if (src->empty()) {
        m_readout->setText(tr("no data yet"));
        return;
    }
    const SeriesStore &store = *src;
    const double t = std::isfinite(m_cursorT) ? m_cursorT : store.lastTime();
    const std::size_t i = store.nearest(t);
    m_readout->setText(readoutText(&store, i, from));
    fitReadout(from);
}

QString Dashboard::readoutText(const SeriesStore *store, std::size_t i, const QString &from) const
{
    // store == nullptr: the widest text the values can give (fitReadout).
    using C = SeriesStore::Channel;
    const QString widest = QStringLiteral("-8.888e-88");
    auto v = [&](int c, double scale = 1.0) {
        return store ? number(static_cast<double>(store->value(c, i)) * scale) : widest;
    };
    // Symbols in bold: the hat of σ̂, ζ̂ only shows in the bold face of small fonts.
    QString text = from + (std::isfinite(m_cursorT) ? tr("cursor ") : tr("latest ")) +
                   QStringLiteral("<b>t</b> = %1 %2")
                       .arg(store ? number(store->time(i)) : widest, m_setup.timeUnit);
    const QString ou = m_displayUnit.isEmpty() ? QString() : QLatin1Char(' ') + m_displayUnit;
    const QString iu = m_setup.uUnit.isEmpty() ? QString() : QLatin1Char(' ') + m_setup.uUnit;
    text += QStringLiteral(" | <b>y*</b> %1%2 | <b>y</b> %3%2 | <b>u</b> %4%5 | <b>e</b> %6%2 | "
                           "<b>σ̂</b> %7%2 | <b>ζ̂</b> %8%2")
                .arg(v(C::YRef, m_scale), ou, v(C::Y, m_scale), v(C::U), iu, v(C::E, m_scale),
                     v(C::SigmaHat, m_scale), v(C::ZetaHat, m_scale));
    text += QStringLiteral(" | <b>χ</b> %1 (duty %2) | <b>λ</b> %3 | <b>s</b> %4%5")
                .arg(v(C::Chi), v(C::ChiMean), v(C::Lambda), v(C::SlidingS, m_scale), ou);
    const SeriesStore &orders = store ? *store : m_store;
    for (int k = 0; k < orders.nb(); ++k)
        text += QStringLiteral(" | <b>b̂%1</b> %2").arg(k + 1).arg(v(C::Theta + k, m_scale));
    for (int k = 0; k < orders.na(); ++k)
        text += QStringLiteral(" | <b>â%1</b> %2").arg(k + 1).arg(v(C::Theta + orders.nb() + k));
    return text;
}

void Dashboard::fitReadout(const QString &from)
{
    // As many lines as the widest values need at this width (at least two), so that no line
    // is cut off and the plots below do not move as the values change.
    const int w = m_readout->contentsRect().width();
    if (w <= 0)
        return;
    m_readoutFrom = from;
    QString plain = readoutText(nullptr, 0, from);
    plain.remove(QStringLiteral("<b>")).remove(QStringLiteral("</b>"));
    if (w == m_readoutFitWidth && plain == m_readoutFitText)
        return; // measured already: a new value does not change it
    m_readoutFitWidth = w;
    m_readoutFitText = plain;
    QFont bold = m_readout->font();
    bold.setBold(true); // wider than the mixed text: never too few lines
    const QFontMetrics fm(bold);
    const int lines =
        std::max(2, fm.boundingRect(QRect(0, 0, w, 100000), Qt::TextWordWrap, plain).height() /
                        std::max(1, fm.lineSpacing()));
    const int h = lines * QFontMetrics(m_readout->font()).lineSpacing() + 2;
    if (m_readout->height() != h)
        m_readout->setFixedHeight(h);
}

bool Dashboard::savePng(const QString &path, const QStringList &header, QString *error) const
{
    // The plots (not the controls above them, without the mouse cursor's line) under the
    // header: its first line as the title, the others below it; the same lines in the PNG's
    // text chunks (Title, Description).
    for (PlotView *p : m_plots)
        p->setCursorTime(kNaN);
    const QImage plots = m_grid->grab().toImage();
    for (PlotView *p : m_plots)
        p->setCursorTime(m_cursorT);
    QFont titleFont = font();
    titleFont.setPointSize(11);
    titleFont.setBold(true);
    QFont lineFont = font();
    lineFont.setPointSize(9);
    const QFontMetrics tm(titleFont), lm(lineFont);
    const int pad = 6;
    int headerHeight = 0;
    for (int i = 0; i < header.size(); ++i)
        headerHeight += (i == 0 ? tm : lm).lineSpacing();
    if (headerHeight > 0)
        headerHeight += 2 * pad;
    const qreal dpr = plots.devicePixelRatio();
    QImage image(plots.width(), plots.height() + static_cast<int>(headerHeight * dpr),
                 QImage::Format_RGB32);
    image.setDevicePixelRatio(dpr);
    image.fill(Qt::white);
    {
        QPainter painter(&image);
        painter.setRenderHint(QPainter::TextAntialiasing);
        painter.setPen(QColor(20, 20, 20));
        int y = pad;
        const int w = static_cast<int>(plots.width() / dpr) - 2 * pad;
        for (int i = 0; i < header.size(); ++i) {
            const QFontMetrics &fm = i == 0 ? tm : lm;
            painter.setFont(i == 0 ? titleFont : lineFont);
            painter.drawText(QRect(pad, y, w, fm.lineSpacing()), Qt::AlignLeft | Qt::AlignVCenter,
                             fm.elidedText(header[i], Qt::ElideRight, w));
            y += fm.lineSpacing();
        }
        painter.drawImage(QPointF(0, headerHeight), plots);
    }
    if (!header.isEmpty()) {
        image.setText(QStringLiteral("Title"), header.first());
        image.setText(QStringLiteral("Description"), header.mid(1).join(QLatin1Char('\n')));
        image.setText(QStringLiteral("Software"), QStringLiteral("riasmc-tuner"));
    }
    if (plots.isNull()) {
        if (error)
            *error = tr("cannot write %1: the plots could not be drawn").arg(path);
        return false;
    }
    return app::savePng(image, path, error);
}

} // namespace riasmc::ui
