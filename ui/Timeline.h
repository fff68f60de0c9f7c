#pragma once

#include <QWidget>

class QLabel;
class QSlider;
class QTimer;
class QToolButton;

namespace weft::ui {

//! Frame slider with the frame number, and play/pause at the clip's frame rate (looping).
class Timeline : public QWidget {
  Q_OBJECT
 public:
  explicit Timeline(QWidget* parent = nullptr);

  //! Sets the frame range (count frames, first file number for the label) and the rate.
  void setClip(int frameCount, int firstNumber, double fps);
  int frame() const;
  int frameCount() const { return frameCount_; }
  bool isPlaying() const;

 public slots:
  void setFrame(int index);
  void togglePlay();
  void stop();

 signals:
  //! The current frame index changed (by scrubbing, playback or setFrame).
  void frameChanged(int index);

 private:
  void updateLabel();

  QToolButton* play_;
  QSlider* slider_;
  QLabel* label_;
  QTimer* timer_;
  int frameCount_ = 0;
  int firstNumber_ = 0;
};

}  // namespace weft::ui
