#include "PlacementTool.h"

#include <QAction>
#include <QLineF>
#include <QToolBar>
#include <cmath>

#include "ClipViewer.h"
#include "FramePresenter.h"
#include "MainWindow.h"
#include "ProjectDocument.h"
#include "TexturePanel.h"
#include "Timeline.h"
#include "clip/UvMap.h"
#include "common/Error.h"
#include "retexture/FabricTexture.h"
#include "retexture/RenderJob.h"

namespace weft::ui {

PlacementTool::PlacementTool(MainWindow& window, QToolBar* bar)
    : QObject(&window), window_(window) {
  action_ = bar->addAction(tr("Place"));
  action_->setCheckable(true);
  action_->setShortcut(Qt::Key_P);
  action_->setToolTip(
      tr("Handles on the garment: drag inside the ring to move the texture, the ring to turn it, "
         "the square to scale it (P)"));
  connect(action_, &QAction::toggled, this, [this](bool on) {
    if (on) {
      window_.setMaskTool("none");
      const QString layer = window_.layer();
      if (layer != "retextured" && layer != "split") window_.setLayer("retextured");
    }
    window_.showCurrentFrame();
  });
  connect(window.viewer(), &ClipViewer::placementDragged, this, &PlacementTool::drag);
}

bool PlacementTool::active() const {
  return action_->isChecked();
}

void PlacementTool::update(int index, const std::string& layer) {
  const bool on = active() && (layer == "retextured" || layer == "split") &&
                  window_.clip()->has(ClipLayer::Mask, index);
  if (on && anchor_.frame != index) anchor_ = anchorOn(index);
  if (!on || anchor_.radius <= 0) {
    window_.viewer()->setPlacementHandles(false);
    return;
  }
  window_.viewer()->setPlacementHandles(true, anchor_.centre, anchor_.radius,
                                        window_.texturePanel()->placement().rotationDegrees);
}

PlacementTool::Anchor PlacementTool::anchorOn(int index) const {
  // About the garment's centre, a fifth of its size across.
  Anchor a;
  a.frame = index;
  const Clip& clip = *window_.clip();
  const Image mask = clip.mask(index);
  double sx = 0, sy = 0, n = 0;
  int x0 = mask.width, y0 = mask.height, x1 = 0, y1 = 0;
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x)
      if (mask.at(x, y) >= 0.5f) {
        sx += x + 0.5, sy += y + 0.5, ++n;
        x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
      }
  if (n == 0) return a;
  a.centre = QPointF(sx / n, sy / n);
  a.radius = 0.2 * std::min(x1 - x0 + 1, y1 - y0 + 1);
  // The map under the centre: where the drags are measured on the cloth.
  const UvMap uv = readUvMap(
      std::filesystem::path(window_.document()->resultFolder().toStdString()) / "uv", clip, index);
  const int cx = std::clamp(int(a.centre.x()), 0, uv.width - 1),
            cy = std::clamp(int(a.centre.y()), 0, uv.height - 1);
  a.onCloth = uv.at(cx, cy, 3) > 0.5f && uvJacobian(uv, cx, cy, seamStep(uv), a.jacobian);
  a.u = uv.at(cx, cy, 0);
  a.v = uv.at(cx, cy, 1);
  return a;
}

void PlacementTool::drag(const QString& handle, QPointF from, QPointF to) {
  if (!window_.clip() || anchor_.frame != window_.timeline()->frame() || !anchor_.onCloth)
    return;  // no map under the handles
  try {
    const float* J = anchor_.jacobian;
    const double k = clothCmPerPixel(*window_.clip()), u = k * anchor_.u, v = k * anchor_.v;
    const TexturePlacement p = window_.texturePanel()->placement();
    TexturePlacement changed = p;
    const QPointF c = anchor_.centre, d = to - from;
    if (handle == "move") {
      changed = draggedBy(p, k * (J[0] * d.x() + J[1] * d.y()), k * (J[2] * d.x() + J[3] * d.y()));
    } else if (handle == "rotate") {
      // Clockwise on screen turns the pattern clockwise (on a mirrored map the cloth's sense
      // flips).
      const double turn = std::atan2(to.y() - c.y(), to.x() - c.x()) -
                          std::atan2(from.y() - c.y(), from.x() - c.x());
      const double sign = J[0] * J[3] - J[1] * J[2] >= 0 ? 1 : -1;
      changed.rotationDegrees = std::remainder(p.rotationDegrees - sign * turn * 180 / M_PI, 360.0);
      changed = keepingPointFixed(p, changed, u, v);
    } else if (handle == "scale") {
      const double before = QLineF(c, from).length(), after = QLineF(c, to).length();
      if (before < 1) return;
      changed.cmPerRepeat = std::clamp(p.cmPerRepeat * after / before, 0.5, 1000.0);
      changed = keepingPointFixed(p, changed, u, v);
    }
    window_.texturePanel()->setPlacement(changed);
  } catch (const Error& e) {
    window_.statusMessage(QString::fromStdString(e.what()));
  }
}

}  // namespace weft::ui
