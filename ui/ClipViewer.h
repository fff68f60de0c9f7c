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
  //! In the before/after split, a left-button drag moves the divider (dividerDragged) instead
  //! of panning.
  void setDividerDrag(bool on) { dividerDrag_ = on; }
  //! On-canvas placement handles about `centre` (picture pixels): drag inside the ring to move the
  //! pattern, the ring to turn it, the square on the ring to scale it. Hidden when `visible` is
  //! off.
  void setPlacementHandles(bool visible, QPointF centre = {}, double radius = 0,
                           double angleDegrees = 0);
  bool placementHandlesVisible() const { return handles_; }
  QPointF handleCentre() const { return handleCentre_; }
  double handleRadius() const { return handleRadius_; }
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
  //! A drag of a placement handle ("move", "rotate" or "scale") from one picture point to the next.
  void placementDragged(const QString& handle, QPointF from, QPointF to);
  //! The split's divider dragged to this share (0-1) of the picture's width.
  void dividerDragged(double share);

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
  bool handles_ = false;
  QPointF handleCentre_;
  double handleRadius_ = 0, handleAngle_ = 0;
  QString dragging_;  // the handle being dragged
  QPointF lastHandlePoint_;
  //! The handle under a widget position ("" for none).
  QString handleAt(QPointF widgetPoint) const;
  double zoom_ = 1.0;
  QPointF offset_;  // widget position of the picture's top-left corner
  QPointF dragStart_;
  bool fitted_ = true;  // keep fitting on resize until the user zooms or pans
  bool painting_ = false;
  bool dividerDrag_ = false;
  bool stroking_ = false;
};

}  // namespace weft::ui
