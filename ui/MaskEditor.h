#pragma once

#include <QObject>
#include <QPointF>
#include <QRectF>
#include <filesystem>
#include <vector>

#include "clip/Clip.h"
#include "io/Image.h"

class QUndoStack;

namespace weft::ui {

//! Mask editing on one frame at a time, of the garment's mask or of the holdout (what is in front
//! of the garment): a round brush or eraser of a size and hardness, a box that GrabCut fills, and
//! a GrabCut refinement of the painted matte; each edit an undoable command (written to the clip's
//! masks/ or holdout/ file when done or undone, atomically, so no stroke is lost).
class MaskEditor : public QObject {
  Q_OBJECT
 public:
  enum class Tool { None, Brush, Eraser, Box };

  explicit MaskEditor(QObject* parent = nullptr);
  ~MaskEditor() override;

  //! The clip whose masks are edited (nullptr: none); clears the undo history.
  void setClip(const Clip* clip);
  //! The same clip, opened again (it lists a new mask file): the history stays.
  void rebind(const Clip* clip) { clip_ = clip; }
  //! The frame strokes go to; loads its matte (an empty one where it has none).
  void setFrame(int frame);
  //! What strokes paint: ClipLayer::Mask (the default) or ClipLayer::Holdout; reloads the frame.
  void setLayer(ClipLayer layer);
  ClipLayer layer() const { return layer_; }
  void setTool(Tool tool) { tool_ = tool; }
  Tool tool() const { return tool_; }
  void setSize(double pixels) { size_ = pixels; }
  double size() const { return size_; }
  void setHardness(double hardness) { hardness_ = hardness; }

  void beginStroke(QPointF imagePoint);
  void continueStroke(QPointF imagePoint);
  void endStroke();

  //! The box being dragged (Box tool), in picture pixels; empty when none.
  QRectF box() const { return box_; }
  //! GrabCut on the frame, started from the painted mask (its edge may move, its core stays):
  //! rough strokes become the garment's outline. False (and nothing changes) without a mask.
  bool refineWithGrabCut();
  //! Frames whose garment mask was edited since the clip was opened: the keyframes to propagate
  //! from.
  std::vector<int> editedFrames() const;

  const Image& mask() const { return mask_; }
  QUndoStack* undoStack() const { return undo_; }

 signals:
  //! The mask or holdout of `frame` changed on disk (a stroke, an undo or a redo).
  void maskChanged(int frame);

 private:
  friend class MaskStroke;
  void dab(QPointF centre);
  void store(int frame, ClipLayer layer, const Image& matte);
  void push(const QString& what, Image after);

  const Clip* clip_ = nullptr;
  int frame_ = -1;
  ClipLayer layer_ = ClipLayer::Mask;
  Image mask_;  // the matte being painted, of layer_
  Image before_;
  QPointF last_;
  QPointF boxStart_;
  QRectF box_;
  std::vector<int> edited_;
  bool stroking_ = false;
  Tool tool_ = Tool::None;
  double size_ = 12;
  double hardness_ = 0.8;
  QUndoStack* undo_;
};

}  // namespace weft::ui
