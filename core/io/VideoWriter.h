#pragma once

#include <filesystem>
#include <memory>

#include "io/Image.h"

namespace weft {

//! Writes display-encoded RGB frames to a video file through OpenCV's FFmpeg backend
//! (H.264 for .mp4/.mov/.mkv, Motion-JPEG for .avi). The file appears under its name only once
//! close() succeeded, so an interrupted export never leaves a broken video in place.
class VideoWriter {
 public:
  //! Throws weft::Error naming the file when no encoder opens.
  VideoWriter(const std::filesystem::path& path, int width, int height, double fps);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  //! Appends one frame (RGB or RGBA in [0, 1], the writer's size).
  void write(const Image& frame);
  //! Finishes the file and moves it into place.
  void close();

  //! True when the extension names a container this writer handles.
  static bool isVideoFile(const std::filesystem::path& path);

 private:
  struct Encoder;
  std::filesystem::path path_;
  std::filesystem::path temporary_;
  std::unique_ptr<Encoder> encoder_;
  int width_;
  int height_;
};

}  // namespace weft
