#pragma once
// Building the panels' widgets: each one named (the object name the tests, the operator
// guard and the settings find it by), with its tool tip where it has one.
#include <QPushButton>
#include <QSpinBox>
#include <QString>
#include <utility>

namespace riasmc::ui {

/// A new W(args...) with the object name name.
template <class W, class... Args> W *named(const char *name, Args &&...args)
{
    auto *w = new W(std::forward<Args>(args)...);
    w->setObjectName(QLatin1String(name));
    return w;
}

/// A push button named name, showing text, with its tool tip.
inline QPushButton *namedButton(const char *name, const QString &text, const QString &tip)
{
    auto *b = named<QPushButton>(name, text);
    b->setToolTip(tip);
    return b;
}

/// A spin box named name over lo .. hi at value, with its tool tip (none if empty).
inline QSpinBox *namedSpinBox(const char *name, int lo, int hi, int value,
                              const QString &tip = QString())
{
    auto *s = named<QSpinBox>(name);
    s->setRange(lo, hi);
    s->setValue(value);
    if (!tip.isEmpty())
        s->setToolTip(tip);
    return s;
}

} // namespace riasmc::ui
