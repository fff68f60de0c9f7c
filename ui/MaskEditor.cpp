#include "MaskEditor.h"

#include <QUndoStack>
#include <algorithm>
#include <cmath>

#include "clip/Clip.h"
#include "io/ImageIO.h"

namespace weft::ui {

//! One finished stroke: the frame's mask before and after it.
class MaskStroke : public QUndoCommand {
 public:
  MaskStroke(MaskEditor* editor, int frame, Image before, Image after)
      : QUndoCommand(QObject::tr("Paint the mask")), editor_(editor), frame_(frame), before_(std::move(before)),
        after_(std::move(after)) {}
  void undo() override { editor_->store(frame_, before_); }
  void redo() override { editor_->store(frame_, after_); }

 private:
  MaskEditor* editor_;
  int frame_;
  Image before_, after_;
};

MaskEditor::MaskEditor(QObject* parent) : QObject(parent), undo_(new QUndoStack(this)) {}

MaskEditor::~MaskEditor() = default;

void MaskEditor::setClip(const Clip* clip) {
  clip_ = clip;
  undo_->clear();
  frame_ = -1;
  mask_ = Image();
}

void MaskEditor::setFrame(int frame) {
  if (!clip_ || frame < 0 || frame >= clip_->frameCount()) return;
  frame_ = frame;
  if (clip_->has(ClipLayer::Mask, frame)) {
    mask_ = clip_->mask(frame);
  } else {
    mask_ = Image::make(clip_->width(), clip_->height(), 1);
    mask_.storedType = PixelType::UInt8;
  }
}

void MaskEditor::beginStroke(QPointF p) {
  if (tool_ == Tool::None || frame_ < 0) return;
  before_ = mask_;
  stroking_ = true;
  last_ = p;
  dab(p);
}

void MaskEditor::continueStroke(QPointF p) {
  if (!stroking_) return;
  // Dabs a quarter of the brush apart, so that fast strokes stay continuous.
  const double spacing = std::max(1.0, size_ / 4), length = std::hypot(p.x() - last_.x(), p.y() - last_.y());
  const int steps = std::max(1, static_cast<int>(length / spacing));
  for (int k = 1; k <= steps; ++k) dab(last_ + (p - last_) * (double(k) / steps));
  last_ = p;
}

void MaskEditor::endStroke() {
  if (!stroking_) return;
  stroking_ = false;
  undo_->push(new MaskStroke(this, frame_, before_, mask_));  // push runs redo(): the file is written
}

void MaskEditor::dab(QPointF centre) {
  const double radius = size_ / 2, core = radius * std::clamp(hardness_, 0.0, 1.0);
  const int x0 = std::max(0, int(std::floor(centre.x() - radius))), x1 = std::min(mask_.width - 1, int(std::ceil(centre.x() + radius)));
  const int y0 = std::max(0, int(std::floor(centre.y() - radius))), y1 = std::min(mask_.height - 1, int(std::ceil(centre.y() + radius)));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double d = std::hypot(x + 0.5 - centre.x(), y + 0.5 - centre.y());
      if (d > radius) continue;
      const float w = static_cast<float>(d <= core ? 1.0 : (radius - d) / std::max(1e-6, radius - core));
      float& m = mask_.at(x, y);
      m = tool_ == Tool::Brush ? std::max(m, w) : std::min(m, 1 - w);
    }
}

void MaskEditor::store(int frame, const Image& mask) {
  if (!clip_) return;
  std::filesystem::path path = clip_->layerPath(ClipLayer::Mask, frame);
  if (path.empty()) {
    path = clip_->layerDirectory(ClipLayer::Mask) / frameFileName(clip_->frameNumber(frame), ".png");
    std::filesystem::create_directories(path.parent_path());
  }
  writeImage(path, mask, PixelType::UInt8);
  if (frame == frame_) mask_ = mask;
  emit maskChanged(frame);
}

}  // namespace weft::ui
