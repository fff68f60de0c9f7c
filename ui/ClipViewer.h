#pragma once

#include <QImage>
#include <QPointF>
#include <QRectF>
#include <QWidget>

namespace weft::ui {

//! Shows one frame with zoom (mouse wheel, about the cursor), pan (drag) and fit-to-window.
class ClipViewer : public QWidget {
  Q_OBJECT
 public:
  explicit ClipViewer(QWidget* parent = nullptr);

  //! Replaces the picture; the view (zoom, pan) is kept unless the size changed.
  void setImage(const QImage& image);
  const QImage& image() const { return image_; }
  double zoom() const { return zoom_; }
  //! In painting mode the left button paints (stroke signals) and the middle button pans.
  void setPainting(bool painting);
  //! A dashed rectangle drawn over the picture (picture pixels; empty: none), e.g. a GrabCut box.
  void setOverlayRect(const QRectF& rect);
  //! The picture's pixel coordinates of a widget position.
  QPointF toImage(QPointF widgetPoint) const { return (widgetPoint - offset_) / zoom_; }

 public slots:
  //! Scales the picture to fill the widget, centred.
  void fitToWindow();
  void setZoom(double zoom);

 signals:
  //! A file or folder was dropped on the viewer.
  void pathDropped(const QString& path);
  //! A paint stroke, in the picture's pixel coordinates.
  void strokeBegan(QPointF imagePoint);
  void strokeMoved(QPointF imagePoint);
  void strokeEnded();

 protected:
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;
  void paintEvent(QPaintEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;

 private:
  QImage image_;
  QRectF overlay_;
  double zoom_ = 1.0;
  QPointF offset_;  // widget position of the picture's top-left corner
  QPointF dragStart_;
  bool fitted_ = true;  // keep fitting on resize until the user zooms or pans
  bool painting_ = false;
  bool stroking_ = false;
};

}  // namespace weft::ui
