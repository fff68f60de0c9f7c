#include "io/VideoReader.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>

#include "common/Error.h"

namespace fs = std::filesystem;

namespace weft {

struct VideoReader::Capture {
  cv::VideoCapture capture;
};

namespace {
// Decoding on a little is cheaper than a seek back to the previous key frame.
constexpr int kMaxForwardDecode = 12;
}  // namespace

VideoReader::VideoReader(const fs::path& path, size_t cacheFrames)
    : path_(path), capture_(std::make_unique<Capture>()), cacheFrames_(cacheFrames) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path.string() + ": file not found");
  if (!capture_->capture.open(path.string(), cv::CAP_FFMPEG))
    throw Error(path.string() + ": the video will not open (not a video, or a codec FFmpeg lacks)");
  frameCount_ = static_cast<int>(std::lround(capture_->capture.get(cv::CAP_PROP_FRAME_COUNT)));
  width_ = static_cast<int>(capture_->capture.get(cv::CAP_PROP_FRAME_WIDTH));
  height_ = static_cast<int>(capture_->capture.get(cv::CAP_PROP_FRAME_HEIGHT));
  fps_ = capture_->capture.get(cv::CAP_PROP_FPS);
  if (frameCount_ <= 0 || width_ <= 0 || height_ <= 0)
    throw Error(path.string() + ": the video has no decodable frames");
}

VideoReader::~VideoReader() = default;

Image VideoReader::decodeNext() {
  cv::Mat bgr;
  if (!capture_->capture.read(bgr) || bgr.empty()) {
    throw Error(path_.string() + ": cannot decode frame " + std::to_string(nextIndex_) + " of " +
                std::to_string(frameCount_) + " (damaged or truncated video)");
  }
  ++nextIndex_;
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  Image image = Image::make(rgb.cols, rgb.rows, 3);
  image.storedType = PixelType::UInt8;
  for (int y = 0; y < rgb.rows; ++y) {
    const uint8_t* row = rgb.ptr<uint8_t>(y);
    float* out = &image.at(0, y);
    for (int i = 0; i < rgb.cols * 3; ++i) out[i] = row[i] / 255.0f;
  }
  return image;
}

Image VideoReader::frame(int i) {
  if (i < 0 || i >= frameCount_) {
    throw Error(path_.string() + ": frame " + std::to_string(i) + " is out of range (the video has " +
                std::to_string(frameCount_) + " frames)");
  }
  for (auto it = cache_.begin(); it != cache_.end(); ++it) {
    if (it->first == i) {
      cache_.splice(cache_.begin(), cache_, it);
      return cache_.front().second;
    }
  }
  if (i < nextIndex_ || i > nextIndex_ + kMaxForwardDecode) {
    capture_->capture.set(cv::CAP_PROP_POS_FRAMES, i);
    nextIndex_ = i;
  }
  Image image;
  while (nextIndex_ <= i) {
    const int index = nextIndex_;
    image = decodeNext();
    cache_.emplace_front(index, image);
    if (cache_.size() > cacheFrames_) cache_.pop_back();
  }
  return image;
}

}  // namespace weft
