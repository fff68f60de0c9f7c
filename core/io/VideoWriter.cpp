#include "io/VideoWriter.h"

#include <unistd.h>

#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cmath>

#include "common/Error.h"

namespace fs = std::filesystem;

namespace weft {

struct VideoWriter::Encoder {
  cv::VideoWriter writer;
};

namespace {
std::string lowerExtension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}
}  // namespace

bool VideoWriter::isVideoFile(const fs::path& path) {
  const std::string ext = lowerExtension(path);
  return ext == ".mp4" || ext == ".mov" || ext == ".mkv" || ext == ".avi";
}

VideoWriter::VideoWriter(const fs::path& path, int width, int height, double fps)
    : path_(path), encoder_(std::make_unique<Encoder>()), width_(width), height_(height) {
  if (!isVideoFile(path))
    throw Error(path.string() + ": not a video file name (use .mp4, .mov, .mkv or .avi)");
  std::error_code ec;
  if (!path.parent_path().empty()) fs::create_directories(path.parent_path(), ec);
  temporary_ = path.parent_path() /
               ("." + path.stem().string() + ".tmp" + std::to_string(::getpid()) +
                path.extension().string());
  const int fourcc = lowerExtension(path) == ".avi" ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G')
                                                    : cv::VideoWriter::fourcc('a', 'v', 'c', '1');
  if (!encoder_->writer.open(temporary_.string(), cv::CAP_FFMPEG, fourcc, fps,
                             cv::Size(width, height))) {
    throw Error(path.string() + ": no video encoder would open for " + std::to_string(width) + "x" +
                std::to_string(height) + " at " + std::to_string(fps) + " fps");
  }
}

VideoWriter::~VideoWriter() {
  if (encoder_->writer.isOpened()) {
    encoder_->writer.release();
    std::error_code ec;
    fs::remove(temporary_, ec);  // never finished: leave no partial file behind
  }
}

void VideoWriter::write(const Image& frame) {
  if (frame.width != width_ || frame.height != height_ || frame.channels < 3) {
    throw Error(path_.string() + ": frame of " + std::to_string(frame.width) + "x" +
                std::to_string(frame.height) + "x" + std::to_string(frame.channels) +
                " does not fit the video's " + std::to_string(width_) + "x" +
                std::to_string(height_) + " RGB");
  }
  cv::Mat bgr(height_, width_, CV_8UC3);
  for (int y = 0; y < height_; ++y) {
    uint8_t* row = bgr.ptr<uint8_t>(y);
    for (int x = 0; x < width_; ++x) {
      for (int c = 0; c < 3; ++c) {
        const float v = std::clamp(frame.at(x, y, 2 - c), 0.0f, 1.0f);
        row[3 * x + c] = static_cast<uint8_t>(std::lround(v * 255.0f));
      }
    }
  }
  encoder_->writer.write(bgr);
}

void VideoWriter::close() {
  encoder_->writer.release();
  std::error_code ec;
  fs::rename(temporary_, path_, ec);
  if (ec) throw Error(path_.string() + ": cannot finish the video (" + ec.message() + ")");
}

}  // namespace weft
