#include "MaskEditor.h"

#include <QUndoStack>
#include <algorithm>
#include <cmath>

#include "clip/Clip.h"
#include "ingest/Masks.h"
#include "io/ImageIO.h"

namespace weft::ui {

//! One finished stroke: the frame's matte (of one layer) before and after it.
class MaskStroke : public QUndoCommand {
 public:
  MaskStroke(MaskEditor* editor, const QString& what, int frame, ClipLayer layer, Image before,
             Image after)
      : QUndoCommand(what),
        editor_(editor),
        frame_(frame),
        layer_(layer),
        before_(std::move(before)),
        after_(std::move(after)) {}
  void undo() override { editor_->store(frame_, layer_, before_); }
  void redo() override { editor_->store(frame_, layer_, after_); }

 private:
  MaskEditor* editor_;
  int frame_;
  ClipLayer layer_;
  Image before_, after_;
};

MaskEditor::MaskEditor(QObject* parent) : QObject(parent), undo_(new QUndoStack(this)) {}

MaskEditor::~MaskEditor() = default;

void MaskEditor::setClip(const Clip* clip) {
  clip_ = clip;
  undo_->clear();
  edited_.clear();
  frame_ = -1;
  mask_ = Image();
}

void MaskEditor::setFrame(int frame) {
  if (!clip_ || frame < 0 || frame >= clip_->frameCount()) return;
  frame_ = frame;
  if (clip_->has(layer_, frame)) {
    mask_ = layer_ == ClipLayer::Holdout ? clip_->holdout(frame) : clip_->mask(frame);
  } else {
    mask_ = Image::make(clip_->width(), clip_->height(), 1);
    mask_.storedType = PixelType::UInt8;
  }
}

void MaskEditor::setLayer(ClipLayer layer) {
  layer_ = layer;
  setFrame(frame_);
}

void MaskEditor::beginStroke(QPointF p) {
  if (tool_ == Tool::None || frame_ < 0) return;
  before_ = mask_;
  stroking_ = true;
  last_ = p;
  if (tool_ == Tool::Box) {
    boxStart_ = p;
    box_ = QRectF(p, p);
    return;
  }
  dab(p);
}

void MaskEditor::continueStroke(QPointF p) {
  if (!stroking_) return;
  if (tool_ == Tool::Box) {
    box_ = QRectF(boxStart_, p).normalized();
    return;
  }
  // Dabs a quarter of the brush apart, so that fast strokes stay continuous.
  const double spacing = std::max(1.0, size_ / 4),
               length = std::hypot(p.x() - last_.x(), p.y() - last_.y());
  const int steps = std::max(1, static_cast<int>(length / spacing));
  for (int k = 1; k <= steps; ++k) dab(last_ + (p - last_) * (double(k) / steps));
  last_ = p;
}

void MaskEditor::endStroke() {
  if (!stroking_) return;
  stroking_ = false;
  if (tool_ != Tool::Box) {
    push(tr("Paint the mask"), mask_);
    return;
  }
  const QRect r = box_.toAlignedRect().intersected(QRect(0, 0, mask_.width, mask_.height));
  box_ = QRectF();
  if (r.width() < 4 || r.height() < 4) return;  // a click, not a box
  const Image frame = clip_->frame(frame_);
  push(tr("GrabCut in a box"), grabCutMask(frame, {r.x(), r.y(), r.width(), r.height()}, nullptr));
}

bool MaskEditor::refineWithGrabCut() {
  if (!clip_ || frame_ < 0) return false;
  // The painted mask's box, with room for its edge to move.
  int x0 = mask_.width, y0 = mask_.height, x1 = -1, y1 = -1;
  for (int y = 0; y < mask_.height; ++y)
    for (int x = 0; x < mask_.width; ++x)
      if (mask_.at(x, y) >= 0.5f)
        x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
  if (x1 < 0) return false;
  const int margin = 16;
  x0 = std::max(0, x0 - margin), y0 = std::max(0, y0 - margin);
  x1 = std::min(mask_.width - 1, x1 + margin), y1 = std::min(mask_.height - 1, y1 + margin);
  before_ = mask_;
  push(tr("Refine the mask with GrabCut"),
       grabCutMask(clip_->frame(frame_), {x0, y0, x1 - x0 + 1, y1 - y0 + 1}, &before_));
  return true;
}

std::vector<int> MaskEditor::editedFrames() const {
  return edited_;
}

void MaskEditor::push(const QString& what, Image after) {
  if (layer_ == ClipLayer::Mask &&
      std::find(edited_.begin(), edited_.end(), frame_) == edited_.end())
    edited_.push_back(frame_);
  after.storedType = PixelType::UInt8;
  undo_->push(new MaskStroke(this, what, frame_, layer_, before_,
                             std::move(after)));  // push runs redo(): the file is written
}

void MaskEditor::dab(QPointF centre) {
  const double radius = size_ / 2, core = radius * std::clamp(hardness_, 0.0, 1.0);
  const int x0 = std::max(0, int(std::floor(centre.x() - radius))),
            x1 = std::min(mask_.width - 1, int(std::ceil(centre.x() + radius)));
  const int y0 = std::max(0, int(std::floor(centre.y() - radius))),
            y1 = std::min(mask_.height - 1, int(std::ceil(centre.y() + radius)));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double d = std::hypot(x + 0.5 - centre.x(), y + 0.5 - centre.y());
      if (d > radius) continue;
      const float w =
          static_cast<float>(d <= core ? 1.0 : (radius - d) / std::max(1e-6, radius - core));
      float& m = mask_.at(x, y);
      m = tool_ == Tool::Brush ? std::max(m, w) : std::min(m, 1 - w);
    }
}

void MaskEditor::store(int frame, ClipLayer layer, const Image& matte) {
  if (!clip_) return;
  std::filesystem::path path = clip_->layerPath(layer, frame);
  if (path.empty()) {
    path = clip_->layerDirectory(layer) / frameFileName(clip_->frameNumber(frame), ".png");
    std::filesystem::create_directories(path.parent_path());
  }
  writeImage(path, matte, PixelType::UInt8);
  if (frame == frame_ && layer == layer_) mask_ = matte;
  emit maskChanged(frame);
}

}  // namespace weft::ui
