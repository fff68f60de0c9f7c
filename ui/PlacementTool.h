#pragma once

#include <QObject>
#include <QPointF>
#include <QString>
#include <string>

class QToolBar;
class QAction;

namespace weft::ui {

class MainWindow;

//! The Place tool: handles over the re-textured garment that move, turn and scale the texture by
//! dragging on the cloth itself (the drag is measured through the fitted map under the handles).
class PlacementTool : public QObject {
  Q_OBJECT
 public:
  //! Adds the Place action to `bar`.
  PlacementTool(MainWindow& window, QToolBar* bar);
  bool active() const;
  //! Shows or hides the handles for frame `index` drawn with `layer`.
  void update(int index, const std::string& layer);
  //! The masks or the fit changed: the anchor is found again.
  void forget() { anchor_.frame = -1; }

 private:
  //! Where the handles sit on a frame and the fitted map under them, read once per frame rather
  //! than on every mouse move of a drag.
  struct Anchor {
    int frame = -1;
    QPointF centre;
    double radius = 0;     // 0: no garment on the frame
    bool onCloth = false;  // the map is valid, with neighbours, under the centre
    double u = 0, v = 0;   // the map there, in its pixels of arc length
    float jacobian[4] = {1, 0, 0, 1};
  };
  Anchor anchorOn(int index) const;
  void drag(const QString& handle, QPointF from, QPointF to);

  MainWindow& window_;
  QAction* action_;
  Anchor anchor_;
};

}  // namespace weft::ui
