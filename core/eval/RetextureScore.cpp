#include "eval/RetextureScore.h"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "clip/Clip.h"
#include "color/ColorConfig.h"
#include "common/Error.h"
#include "io/ImageIO.h"
#include "prepare/Grain.h"

namespace fs = std::filesystem;

namespace weft {

namespace {
constexpr float kRimPixels = 2;

std::vector<fs::path> imagesIn(const fs::path& folder) {
  if (!fs::is_directory(folder))
    throw Error(folder.string() + ": not a folder of re-textured frames");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(folder))
    if (entry.is_regular_file() && isImageFile(entry.path())) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

cv::Mat luma(const Image& encoded) {
  cv::Mat y(encoded.height, encoded.width, CV_32F);
  for (int r = 0; r < encoded.height; ++r)
    for (int c = 0; c < encoded.width; ++c)
      y.at<float>(r, c) =
          rec709Luminance(encoded.at(c, r, 0), encoded.at(c, r, 1), encoded.at(c, r, 2));
  return y;
}

// The SSIM map of two images in 0-1 (Wang et al. 2004: an 11 px Gaussian window of sigma 1.5).
cv::Mat ssimMap(const cv::Mat& a, const cv::Mat& b) {
  const double c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
  auto blur = [](const cv::Mat& m) {
    cv::Mat out;
    cv::GaussianBlur(m, out, cv::Size(11, 11), 1.5);
    return out;
  };
  const cv::Mat ma = blur(a), mb = blur(b);
  const cv::Mat va = blur(a.mul(a)) - ma.mul(ma), vb = blur(b.mul(b)) - mb.mul(mb),
                cov = blur(a.mul(b)) - ma.mul(mb);
  cv::Mat num = (2 * ma.mul(mb) + c1).mul(2 * cov + c2);
  cv::Mat den = (ma.mul(ma) + mb.mul(mb) + c1).mul(va + vb + c2);
  cv::Mat out;
  cv::divide(num, den, out);
  return out;
}
}  // namespace

void to_json(nlohmann::json& j, const RetextureScore& s) {
  j = {{"frames", s.frames},           {"pixels", s.pixels},
       {"retexture_error", s.error},   {"retexture_rim_error", s.rimError},
       {"retexture_ssim", s.ssim},     {"retexture_grain", s.grain},
       {"answer_grain", s.answerGrain}};
}

RetextureScore scoreRetexture(const fs::path& folder, const Clip& truth,
                              const ColorConfig& colors) {
  const fs::path answers = truth.folder() / "gt/answer";
  const std::vector<fs::path> ours = imagesIn(folder);
  if (ours.size() != size_t(truth.frameCount()))
    throw Error(folder.string() + ": " + std::to_string(ours.size()) +
                " re-textured frames, but the clip " + truth.folder().string() + " has " +
                std::to_string(truth.frameCount()));
  RetextureScore score;
  score.frames = truth.frameCount();
  double sum = 0, rimSum = 0, ssimSum = 0;
  size_t rimPixels = 0;
  for (int t = 0; t < truth.frameCount(); ++t) {
    const std::string name = frameFileName(truth.frameNumber(t), "");
    const fs::path answerFile = answers / (name + ".png");
    if (!fs::exists(answerFile))
      throw Error(truth.folder().string() + ": no re-texture answer " + answerFile.string() +
                  " (make the clip with weft-cli synth --answer-texture)");
    const Image answer = readImage(answerFile), mine = readImage(ours[t]);
    if (!mine.sameSize(answer) || mine.channels < 3)
      throw Error(ours[t].string() + ": not an RGB frame of the clip's size");
    const Image mask = truth.mask(t);
    const fs::path holdoutFile = truth.folder() / "gt/holdout" / (name + ".png");
    const Image holdout = fs::exists(holdoutFile) ? readImage(holdoutFile) : Image();
    cv::Mat garment(mask.height, mask.width, CV_8U), distance;
    for (int y = 0; y < mask.height; ++y)
      for (int x = 0; x < mask.width; ++x)
        garment.at<uint8_t>(y, x) =
            mask.at(x, y) >= 0.5f && (holdout.empty() || holdout.at(x, y) < 0.5f) ? 255 : 0;
    cv::distanceTransform(garment, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    const cv::Mat ssim = ssimMap(luma(mine), luma(answer));
    Image within = Image::make(mask.width, mask.height, 1);
    for (int y = 0; y < mask.height; ++y)
      for (int x = 0; x < mask.width; ++x)
        within.at(x, y) = distance.at<float>(y, x) > kRimPixels + 1 ? 1.0f : 0.0f;
    for (int c = 0; c < 3; ++c) {
      score.grain += measureGrain(mine, &within)[c] / (3.0 * truth.frameCount());
      score.answerGrain += measureGrain(answer, &within)[c] / (3.0 * truth.frameCount());
    }
    Image a = answer, b = mine;
    colors.convert(a, truth.settings().colorSpace, colors.linearSpace());
    colors.convert(b, truth.settings().colorSpace, colors.linearSpace());
    for (int y = 0; y < mask.height; ++y)
      for (int x = 0; x < mask.width; ++x) {
        if (!garment.at<uint8_t>(y, x)) continue;
        double d = 0;
        for (int c = 0; c < 3; ++c) d += std::abs(a.at(x, y, c) - b.at(x, y, c));
        sum += d / 3;
        ssimSum += ssim.at<float>(y, x);
        ++score.pixels;
        if (distance.at<float>(y, x) <= kRimPixels) rimSum += d / 3, ++rimPixels;
      }
  }
  if (score.pixels == 0) throw Error(truth.folder().string() + ": no garment pixels to score");
  score.error = sum / score.pixels;
  score.rimError = rimPixels ? rimSum / rimPixels : 0;
  score.ssim = ssimSum / score.pixels;
  return score;
}

}  // namespace weft
