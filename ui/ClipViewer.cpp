#include "ClipViewer.h"

#include <QDragEnterEvent>
#include <QLineF>
#include <QMimeData>
#include <QMouseEvent>
#include <QPainter>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>

namespace weft::ui {

ClipViewer::ClipViewer(QWidget* parent) : QWidget(parent) {
  setMinimumSize(320, 240);
  setFocusPolicy(Qt::StrongFocus);
  setAcceptDrops(true);
  setToolTip(
      tr("Wheel: zoom  ·  Drag: pan (middle button while painting)  ·  F: fit  ·  B / E: brush / "
         "eraser"));
}

void ClipViewer::setImage(const QImage& image) {
  const bool resized = image.size() != image_.size();
  image_ = image;
  if (resized || fitted_) fitToWindow();
  update();
}

void ClipViewer::fitToWindow() {
  fitted_ = true;
  if (image_.isNull()) return;
  zoom_ = std::min(width() / double(image_.width()), height() / double(image_.height()));
  offset_ =
      QPointF((width() - zoom_ * image_.width()) / 2, (height() - zoom_ * image_.height()) / 2);
  update();
}

void ClipViewer::setZoom(double zoom) {
  const QPointF centre(width() / 2.0, height() / 2.0);
  const QPointF picture = (centre - offset_) / zoom_;
  zoom_ = std::clamp(zoom, 0.05, 64.0);
  offset_ = centre - picture * zoom_;
  fitted_ = false;
  update();
}

void ClipViewer::paintEvent(QPaintEvent*) {
  QPainter painter(this);
  painter.fillRect(rect(), QColor(38, 38, 42));
  if (image_.isNull()) {
    painter.setPen(QColor(170, 170, 175));
    painter.drawText(rect(), Qt::AlignCenter,
                     tr("Drop a clip folder, a video or an image sequence here,\n"
                        "or choose File ▸ Open Clip…"));
    return;
  }
  // Smooth when shrinking; nearest when magnifying, so pixels stay inspectable.
  painter.setRenderHint(QPainter::SmoothPixmapTransform, zoom_ < 1.0);
  painter.drawImage(QRectF(offset_, QSizeF(image_.width() * zoom_, image_.height() * zoom_)),
                    image_);
  if (handles_) {
    const QPointF c = offset_ + handleCentre_ * zoom_;
    const double r = handleRadius_ * zoom_, a = handleAngle_ * M_PI / 180;
    const QPointF knob = c + QPointF(std::cos(a), -std::sin(a)) * r;
    for (const auto& [colour, width] :
         {std::pair{QColor(0, 0, 0, 150), 4.0}, std::pair{QColor(255, 230, 60), 1.5}}) {
      painter.setPen(QPen(colour, width));
      painter.setBrush(Qt::NoBrush);
      painter.drawEllipse(c, r, r);
      painter.drawLine(c - QPointF(8, 0), c + QPointF(8, 0));
      painter.drawLine(c - QPointF(0, 8), c + QPointF(0, 8));
      painter.drawLine(c, knob);
      painter.drawRect(QRectF(knob - QPointF(5, 5), QSizeF(10, 10)));
    }
  }
  if (!overlay_.isEmpty()) {
    painter.setPen(QPen(QColor(255, 230, 60), 1.5, Qt::DashLine));
    painter.drawRect(QRectF(offset_ + overlay_.topLeft() * zoom_, overlay_.size() * zoom_));
  }
}

void ClipViewer::setPlacementHandles(bool visible, QPointF centre, double radius,
                                     double angleDegrees) {
  handles_ = visible;
  handleCentre_ = centre;
  handleRadius_ = radius;
  handleAngle_ = angleDegrees;
  setCursor(visible ? Qt::SizeAllCursor : painting_ ? Qt::CrossCursor : Qt::ArrowCursor);
  update();
}

QString ClipViewer::handleAt(QPointF widgetPoint) const {
  if (!handles_) return {};
  const QPointF c = offset_ + handleCentre_ * zoom_;
  const double r = handleRadius_ * zoom_, a = handleAngle_ * M_PI / 180;
  const QPointF knob = c + QPointF(std::cos(a), -std::sin(a)) * r;
  if (QLineF(widgetPoint, knob).length() <= 8) return "scale";
  const double d = QLineF(widgetPoint, c).length();
  if (std::abs(d - r) <= 8) return "rotate";
  return d < r ? "move" : QString();
}

void ClipViewer::setOverlayRect(const QRectF& rect) {
  overlay_ = rect;
  update();
}

void ClipViewer::wheelEvent(QWheelEvent* event) {
  if (image_.isNull()) return;
  const QPointF cursor = event->position();
  const QPointF picture = (cursor - offset_) / zoom_;
  zoom_ = std::clamp(zoom_ * std::pow(1.0015, event->angleDelta().y()), 0.05, 64.0);
  offset_ = cursor - picture * zoom_;
  fitted_ = false;
  update();
}

void ClipViewer::setPainting(bool painting) {
  painting_ = painting;
  setCursor(painting ? Qt::CrossCursor : Qt::ArrowCursor);
}

void ClipViewer::mousePressEvent(QMouseEvent* event) {
  dragStart_ = event->position();
  if (event->button() == Qt::LeftButton && !(dragging_ = handleAt(event->position())).isEmpty()) {
    lastHandlePoint_ = toImage(event->position());
    return;
  }
  if (painting_ && event->button() == Qt::LeftButton && !image_.isNull()) {
    stroking_ = true;
    emit strokeBegan(toImage(event->position()));
  }
}

void ClipViewer::mouseReleaseEvent(QMouseEvent* event) {
  dragging_.clear();
  if (stroking_ && event->button() == Qt::LeftButton) {
    stroking_ = false;
    emit strokeEnded();
  }
}

void ClipViewer::mouseMoveEvent(QMouseEvent* event) {
  if (!dragging_.isEmpty()) {
    const QPointF to = toImage(event->position());
    emit placementDragged(dragging_, lastHandlePoint_, to);
    lastHandlePoint_ = to;
    return;
  }
  if (stroking_) {
    emit strokeMoved(toImage(event->position()));
    return;
  }
  if (dividerDrag_ && (event->buttons() & Qt::LeftButton) && !image_.isNull()) {
    emit dividerDragged(std::clamp(toImage(event->position()).x() / image_.width(), 0.0, 1.0));
    return;
  }
  if (!(event->buttons() & (Qt::LeftButton | Qt::MiddleButton))) return;
  offset_ += event->position() - dragStart_;
  dragStart_ = event->position();
  fitted_ = false;
  update();
}

void ClipViewer::resizeEvent(QResizeEvent*) {
  if (fitted_) fitToWindow();
}

void ClipViewer::dragEnterEvent(QDragEnterEvent* event) {
  if (event->mimeData()->hasUrls()) event->acceptProposedAction();
}

void ClipViewer::dropEvent(QDropEvent* event) {
  const auto urls = event->mimeData()->urls();
  if (urls.isEmpty() || !urls.first().isLocalFile()) return;
  event->acceptProposedAction();
  emit pathDropped(urls.first().toLocalFile());
}

}  // namespace weft::ui
