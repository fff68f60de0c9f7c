#include "Timeline.h"

#include <QHBoxLayout>
#include <QLabel>
#include <QProxyStyle>
#include <QSlider>
#include <QStyle>
#include <QTimer>
#include <QToolButton>

namespace weft::ui {

namespace {
// A click on the scrub bar goes to that frame (a plain QSlider steps a page towards it).
class ClickToFrameStyle : public QProxyStyle {
 public:
  int styleHint(StyleHint hint, const QStyleOption* option, const QWidget* widget,
                QStyleHintReturn* returned) const override {
    if (hint == SH_Slider_AbsoluteSetButtons) return Qt::LeftButton;
    return QProxyStyle::styleHint(hint, option, widget, returned);
  }
};
}  // namespace

Timeline::Timeline(QWidget* parent) : QWidget(parent) {
  play_ = new QToolButton(this);
  play_->setIcon(style()->standardIcon(QStyle::SP_MediaPlay));
  play_->setToolTip(tr("Play / pause (Space)"));
  slider_ = new QSlider(Qt::Horizontal, this);
  slider_->setToolTip(tr("Scrub through the clip"));
  auto* style = new ClickToFrameStyle;
  style->setParent(slider_);
  slider_->setStyle(style);
  label_ = new QLabel(this);
  label_->setMinimumWidth(150);
  timer_ = new QTimer(this);
  auto* layout = new QHBoxLayout(this);
  layout->setContentsMargins(6, 2, 6, 2);
  layout->addWidget(play_);
  layout->addWidget(slider_, 1);
  layout->addWidget(label_);
  connect(play_, &QToolButton::clicked, this, &Timeline::togglePlay);
  connect(slider_, &QSlider::valueChanged, this, [this](int value) {
    updateLabel();
    emit frameChanged(value);
  });
  connect(timer_, &QTimer::timeout, this,
          [this] { slider_->setValue((slider_->value() + 1) % std::max(1, frameCount_)); });
  setClip(0, 0, 25.0);
}

void Timeline::setClip(int frameCount, int firstNumber, double fps) {
  stop();
  frameCount_ = frameCount;
  firstNumber_ = firstNumber;
  timer_->setInterval(static_cast<int>(1000.0 / (fps > 0 ? fps : 25.0)));
  const QSignalBlocker block(slider_);
  slider_->setRange(0, std::max(0, frameCount - 1));
  slider_->setValue(0);
  setEnabled(frameCount > 0);
  updateLabel();
}

int Timeline::frame() const {
  return slider_->value();
}
bool Timeline::isPlaying() const {
  return timer_->isActive();
}
void Timeline::setFrame(int index) {
  slider_->setValue(index);
}

void Timeline::togglePlay() {
  if (timer_->isActive()) {
    stop();
  } else if (frameCount_ > 1) {
    timer_->start();
    play_->setIcon(style()->standardIcon(QStyle::SP_MediaPause));
  }
}

void Timeline::stop() {
  timer_->stop();
  play_->setIcon(style()->standardIcon(QStyle::SP_MediaPlay));
}

void Timeline::updateLabel() {
  label_->setText(frameCount_ == 0 ? tr("no clip")
                                   : tr("frame %1 / %2  (file %3)")
                                         .arg(slider_->value() + 1)
                                         .arg(frameCount_)
                                         .arg(firstNumber_ + slider_->value()));
}

}  // namespace weft::ui
