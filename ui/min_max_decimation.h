#pragma once
// Min/max decimation of a signal to the pixel width of its plot: the time window
// [t0, t1] is cut into one bucket per pixel column, and each bucket contributes its
// smallest and its largest value (in the order they occurred), so that a plot of at most
// 2 points per pixel looks exactly like the plot of every sample (every peak kept), at a
// cost independent of the sample rate once drawn. Buckets of one or two samples keep
// them as they are. NaN values are skipped.
//
// The edges of the buckets depend only on the time axis, so they are computed once per
// plot and frame (bucketEdges) and shared by every series of the plot.
//
// Threading: plain functions; GUI thread in practice.

#include "ui/series_store.h"

#include <QList>
#include <QPointF>
#include <vector>

namespace riasmc::ui {

/// edges[b] .. edges[b+1] is bucket b (logical indices of the store), b = 0..buckets-1.
/// One sample either side of the window is included so that lines reach the plot's edges.
void bucketEdges(const SeriesStore &store, double t0, double t1, int buckets,
                 std::vector<std::size_t> &edges);

/// Replaces out with the decimated points of one channel (value * scale) and widens
/// [yMin, yMax] to the values seen.
void decimateMinMax(const SeriesStore &store, int channel, const std::vector<std::size_t> &edges,
                    double scale, QList<QPointF> &out, double &yMin, double &yMax);

} // namespace riasmc::ui
