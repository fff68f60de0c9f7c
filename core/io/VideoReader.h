#pragma once

#include <array>
#include <filesystem>
#include <list>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "io/Image.h"

namespace weft {

//! Random access to the frames of a video file (anything OpenCV's FFmpeg backend decodes).
//! Seeking a long-GOP H.264 file costs up to half a second, so recently decoded frames are kept
//! in a small cache and reads that move forward a little decode on instead of seeking.
class VideoReader {
 public:
  //! Opens the video; throws weft::Error naming the file when it will not open.
  explicit VideoReader(const std::filesystem::path& path, size_t cacheFrames = 24);
  ~VideoReader();
  VideoReader(const VideoReader&) = delete;
  VideoReader& operator=(const VideoReader&) = delete;

  //! The frame count the video at `path` declares, without what reading it takes besides (the
  //! look at its colour tags through ffprobe): throws as opening it does.
  static int declaredFrameCount(const std::filesystem::path& path);

  int frameCount() const { return frameCount_; }
  int width() const { return width_; }
  int height() const { return height_; }
  double fps() const { return fps_; }
  const std::filesystem::path& path() const { return path_; }

  //! Frame i as RGB in [0, 1] (display-encoded, as stored); throws naming file and frame
  //! when it cannot be decoded.
  Image frame(int i);

 private:
  struct Capture;
  Image decodeNext();

  std::filesystem::path path_;
  std::unique_ptr<Capture> capture_;
  int frameCount_ = 0;
  int width_ = 0;
  int height_ = 0;
  double fps_ = 0.0;
  int nextIndex_ = 0;  // the frame the decoder will return next
  size_t cacheFrames_;
  std::list<std::pair<int, Image>> cache_;  // most recently used first
};

//! The row-major matrix that turns the RGB of OpenCV's decoder (which assumes BT.601) into the RGB
//! of a Y'CbCr stream coded with another matrix, from ffprobe's "pix_fmt,color_space" line of the
//! stream and its height; none for RGB and BT.601 streams.
std::optional<std::array<float, 9>> decoderMatrixCorrection(const std::string& probed, int height);

}  // namespace weft
