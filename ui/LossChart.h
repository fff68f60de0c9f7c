#pragma once

#include <QChartView>
#include <vector>

#include "uvfit/Trainer.h"

class QLineSeries;
class QValueAxis;

namespace weft::ui {

//! The Fit panel's live chart of a fit's losses (total, geo, proxy, tmp) against the step.
class LossChart : public QChartView {
  Q_OBJECT
 public:
  explicit LossChart(QWidget* parent = nullptr);

  //! Forgets the points; the step axis spans `steps` (a fit's planned length, 0: unknown).
  void clear(int steps);
  //! While empty, the step axis follows the planned length.
  void setPlannedSteps(int steps);
  void add(int step, double total, double geo, double prox, double tmp);
  //! A whole fit's losses at once (a finished fit's losses.csv), in place of the points.
  void show(const std::vector<FitStep>& trace);
  //! Points charted so far (all series together).
  int points() const;

 private:
  void setStepRange(int last);

  QValueAxis* steps_;
  QValueAxis* losses_;
  QLineSeries* series_[4];
  int planned_ = 0;
  double largest_ = 0;
};

}  // namespace weft::ui
