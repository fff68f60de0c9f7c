#pragma once

#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "io/Image.h"

namespace weft {

//! How a video is encoded. Travels unchanged from the GUI or the command line to the writer.
struct VideoOptions {
  //! "h264" (8-bit 4:2:0, for review), "prores" (ProRes 422 HQ, 10-bit, for editorial), "mjpeg",
  //! or "auto": ProRes for .mov, Motion-JPEG for .avi, H.264 otherwise.
  std::string codec = "auto";
  //! Copy the first audio track of this file (when it has one), from audioStartSeconds on.
  std::filesystem::path audioFrom;
  double audioStartSeconds = 0;
};

//! Writes display-encoded RGB frames to a video file through the ffmpeg program (16 bits per
//! channel go in, so that 10-bit codecs get the precision). The file appears under its name only
//! once close() succeeded, so an interrupted export never leaves a broken video in place.
class VideoWriter {
 public:
  //! Throws weft::Error naming the file when the name, the codec or ffmpeg itself is unusable.
  VideoWriter(const std::filesystem::path& path, int width, int height, double fps,
              const VideoOptions& options = {});
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  //! Appends one frame (RGB or RGBA in [0, 1], the writer's size).
  void write(const Image& frame);
  //! Finishes the file and moves it into place; throws with ffmpeg's message when encoding failed.
  void close();

  //! True when the extension names a container this writer handles.
  static bool isVideoFile(const std::filesystem::path& path);
  //! The codec "auto" stands for with this file name.
  static std::string codecFor(const std::filesystem::path& path, const std::string& codec);

 private:
  [[noreturn]] void fail(const std::string& what);
  int finishEncoder();

  std::filesystem::path path_;
  std::filesystem::path temporary_;
  std::filesystem::path log_;
  int width_;
  int height_;
  int written_ = 0;  // frames sent
  // A frame's 16-bit RGB as sent, kept from frame to frame: a new one was 12 MB to allocate,
  // clear and fault in for each 1080p frame.
  std::vector<uint16_t> packed_;
  bool audio_ = false;  // -shortest may end the video with a shorter audio track
  int input_ = -1;      // our end of the socket that is ffmpeg's stdin
  pid_t encoder_ = -1;
};

}  // namespace weft
