#include "io/VideoReader.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/Error.h"
#include "common/Process.h"

namespace fs = std::filesystem;

namespace weft {

struct VideoReader::Capture {
  cv::VideoCapture capture;
  std::optional<cv::Matx33f> correction;  // undoes the decoder's BT.601 for other matrices
};

namespace {
// Decoding on a little is cheaper than a seek back to the previous key frame.
constexpr int kMaxForwardDecode = 12;

// ffprobe's "pix_fmt,color_space" line of the first video stream; empty when it cannot run.
std::string probeStream(const fs::path& path) {
  return runProgram({"ffprobe", "-v", "error", "-select_streams", "v:0", "-show_entries",
                     "stream=pix_fmt,color_space", "-of", "csv=p=0", path.string()})
      .output;
}

// RGB -> Y'CbCr for the luma weights kr, kb.
cv::Matx33d yuvFromRgb(double kr, double kb) {
  const double kg = 1 - kr - kb;
  // clang-format off
  return {kr,                   kg,                   kb,
          -kr / (2 * (1 - kb)), -kg / (2 * (1 - kb)), 0.5,
          0.5,                  -kg / (2 * (1 - kr)), -kb / (2 * (1 - kr))};
  // clang-format on
}

// Opens `capture` on the video and returns the frame count it declares; throws naming the file
// when it will not open or declares no frames.
int openCapture(const fs::path& path, cv::VideoCapture& capture) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path.string() + ": file not found");
  if (!capture.open(path.string(), cv::CAP_FFMPEG))
    throw Error(path.string() + ": the video will not open (not a video, or a codec FFmpeg lacks)");
  const int frames = static_cast<int>(std::lround(capture.get(cv::CAP_PROP_FRAME_COUNT)));
  if (frames <= 0) throw Error(path.string() + ": the video has no decodable frames");
  return frames;
}
}  // namespace

// OpenCV's FFmpeg backend turns every Y'CbCr stream into RGB with BT.601's matrix (swscale's
// default), whatever matrix the stream was coded with: a BT.709 file (HD video, and Weft's own
// exports) comes back with green 30 levels too bright. For an untagged stream the matrix follows
// its height (BT.709 from 720 lines up, as players assume).
std::optional<std::array<float, 9>> decoderMatrixCorrection(const std::string& probed, int height) {
  const std::string line = probed.substr(0, probed.find('\n'));
  const size_t comma = std::min(line.find(','), line.size());
  const std::string format = line.substr(0, comma),
                    space = line.substr(std::min(comma + 1, line.size()));
  const bool yuv = format.rfind("yuv", 0) == 0 || format.rfind("nv", 0) == 0;
  if (!format.empty() && !yuv) return std::nullopt;
  double kr = 0.299, kb = 0.114;  // BT.601
  if (space == "bt709" || ((space.empty() || space == "unknown") && height >= 720))
    kr = 0.2126, kb = 0.0722;
  else if (space == "bt2020nc" || space == "bt2020c")
    kr = 0.2627, kb = 0.0593;
  else
    return std::nullopt;
  const cv::Matx33d m = yuvFromRgb(kr, kb).inv() * yuvFromRgb(0.299, 0.114);
  std::array<float, 9> correction;
  for (int i = 0; i < 9; ++i) correction[size_t(i)] = float(m.val[i]);
  return correction;
}

int VideoReader::declaredFrameCount(const fs::path& path) {
  cv::VideoCapture capture;
  return openCapture(path, capture);
}

VideoReader::VideoReader(const fs::path& path, size_t cacheFrames)
    : path_(path), capture_(std::make_unique<Capture>()), cacheFrames_(cacheFrames) {
  frameCount_ = openCapture(path, capture_->capture);
  width_ = static_cast<int>(capture_->capture.get(cv::CAP_PROP_FRAME_WIDTH));
  height_ = static_cast<int>(capture_->capture.get(cv::CAP_PROP_FRAME_HEIGHT));
  fps_ = capture_->capture.get(cv::CAP_PROP_FPS);
  if (width_ <= 0 || height_ <= 0)
    throw Error(path.string() + ": the video has no decodable frames");
  if (const auto m = decoderMatrixCorrection(probeStream(path), height_))
    capture_->correction = cv::Matx33f(m->data());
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
    if (!capture_->correction) continue;
    const cv::Matx33f& m = *capture_->correction;
    for (int x = 0; x < rgb.cols; ++x) {
      float* p = out + 3 * x;
      const float r = p[0], g = p[1], b = p[2];
      for (int c = 0; c < 3; ++c)
        p[c] = std::clamp(m(c, 0) * r + m(c, 1) * g + m(c, 2) * b, 0.0f, 1.0f);
    }
  }
  return image;
}

Image VideoReader::frame(int i) {
  if (i < 0 || i >= frameCount_) {
    throw Error(path_.string() + ": frame " + std::to_string(i) +
                " is out of range (the video has " + std::to_string(frameCount_) + " frames)");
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
