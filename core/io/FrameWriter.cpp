#include "io/FrameWriter.h"

#include "common/AtomicFile.h"
#include "common/Error.h"
#include "io/ImageIO.h"

namespace weft {

FrameWriter::FrameWriter(const std::string& output, int width, int height, double fps,
                         int startFrame, std::optional<PixelType> type, const VideoOptions& video)
    : output_(output), startFrame_(startFrame), type_(type) {
  const std::filesystem::path folder = std::filesystem::path(output).parent_path();
  removeStaleTemporaries(folder.empty() ? "." : folder);
  if (VideoWriter::isVideoFile(output)) {
    video_ = std::make_unique<VideoWriter>(output, width, height, fps, video);
    return;
  }
  pattern_ = SequencePattern::parse(output);
  if (!pattern_ || !isImageFile(pattern_->path(0))) {
    throw Error(output +
                ": not a video file name or an image sequence pattern (write e.g. "
                "out.mp4 or out/frame.####.png)");
  }
}

FrameWriter::~FrameWriter() = default;

void FrameWriter::write(const Image& frame) {
  if (video_)
    video_->write(frame);
  else
    writeImage(pattern_->path(startFrame_ + written_), frame, type_, label_);
  ++written_;
}

void FrameWriter::close() {
  if (video_) video_->close();
}

std::filesystem::path FrameWriter::pathOf(int k) const {
  return pattern_ ? pattern_->path(startFrame_ + k) : std::filesystem::path(output_);
}

}  // namespace weft
