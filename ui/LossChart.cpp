#include "LossChart.h"

#include <QChart>
#include <QLineSeries>
#include <QValueAxis>
#include <algorithm>
#include <cmath>

namespace weft::ui {

namespace {
const char* kLossNames[] = {"total", "geo", "proxy", "tmp"};
}  // namespace

LossChart::LossChart(QWidget* parent) : QChartView(parent) {
  auto* chart = new QChart();
  chart->setTitle(tr("Losses"));
  chart->legend()->setAlignment(Qt::AlignBottom);
  QFont small = chart->legend()->font();
  small.setPointSizeF(small.pointSizeF() * 0.85);
  chart->legend()->setFont(small);
  chart->setMargins(QMargins(4, 4, 4, 4));
  steps_ = new QValueAxis(chart);
  steps_->setTitleText(tr("step"));
  steps_->setLabelFormat("%d");
  losses_ = new QValueAxis(chart);
  losses_->setLabelFormat("%.3g");
  chart->addAxis(steps_, Qt::AlignBottom);
  chart->addAxis(losses_, Qt::AlignLeft);
  for (int k = 0; k < 4; ++k) {
    series_[k] = new QLineSeries(chart);
    series_[k]->setName(tr(kLossNames[k]));
    chart->addSeries(series_[k]);
    series_[k]->attachAxis(steps_);
    series_[k]->attachAxis(losses_);
  }
  setChart(chart);
  setRenderHint(QPainter::Antialiasing);
  setMinimumHeight(200);
  clear(0);
}

void LossChart::clear(int steps) {
  for (QLineSeries* s : series_) s->clear();
  largest_ = 0;
  planned_ = steps;
  setStepRange(0);
  losses_->setRange(0, 1);
}

void LossChart::setPlannedSteps(int steps) {
  planned_ = steps;
  if (points() == 0) setStepRange(0);
}

void LossChart::add(int step, double total, double geo, double prox, double tmp) {
  const double values[4] = {total, geo, prox, tmp};
  for (int k = 0; k < 4; ++k) {
    series_[k]->append(step, values[k]);
    largest_ = std::max(largest_, values[k]);
  }
  setStepRange(step);
  losses_->setRange(0, largest_ * 1.05 + 1e-9);
}

void LossChart::show(const std::vector<FitStep>& trace) {
  QList<QPointF> points[4];
  largest_ = 0;
  for (const FitStep& s : trace) {
    const double values[4] = {s.total, s.geo, s.prox, s.tmp};
    for (int k = 0; k < 4; ++k) {
      if (!std::isfinite(values[k])) continue;  // a step that diverged: nothing to draw
      points[k].append(QPointF(s.iteration, values[k]));
      largest_ = std::max(largest_, values[k]);
    }
  }
  for (int k = 0; k < 4; ++k) series_[k]->replace(points[k]);  // one redraw, not one a point
  setStepRange(trace.empty() ? 0 : trace.back().iteration);
  losses_->setRange(0, largest_ * 1.05 + 1e-9);
}

void LossChart::setStepRange(int last) {
  // Whole steps on the axis: at least ten, so that an empty chart does not label 0, 0.25...
  // as "0 0 0 0 1".
  steps_->setRange(0, std::max({10, last, planned_}));
  steps_->applyNiceNumbers();
}

int LossChart::points() const {
  int n = 0;
  for (const QLineSeries* s : series_) n += s->count();
  return n;
}

}  // namespace weft::ui
