#include "ingest/Masks.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

#include "common/Error.h"
#include "ingest/MaskMatrix.h"

namespace weft {

const std::vector<std::string>& parsingLabelNames(const std::string& labelSet) {
  static const std::vector<std::string> lip{
      "background", "hat",       "hair",     "glove",     "sunglasses", "upper-clothes", "dress",
      "coat",       "socks",     "pants",    "jumpsuits", "scarf",      "skirt",         "face",
      "left-arm",   "right-arm", "left-leg", "right-leg", "left-shoe",  "right-shoe"};
  static const std::vector<std::string> atr{
      "background", "hat",       "hair",     "sunglasses", "upper-clothes", "skirt",
      "pants",      "dress",     "belt",     "left-shoe",  "right-shoe",    "face",
      "left-leg",   "right-leg", "left-arm", "right-arm",  "bag",           "scarf"};
  if (labelSet == "lip") return lip;
  if (labelSet == "atr") return atr;
  throw Error("label set '" + labelSet + "' is unknown (use lip or atr)");
}

namespace {
// Lower case with hyphens: "Upper_Clothing" and "upper clothing" are "upper-clothing".
std::string labelKey(std::string name) {
  for (char& c : name) c = c == '_' || c == ' ' ? '-' : char(std::tolower((unsigned char)c));
  return name;
}

// The groups a selector may name, by words the labels of every set contain: LIP's and ATR's arms
// include the hands, so "hands" there is the glove only.
const std::map<std::string, std::vector<std::string>>& labelGroups() {
  static const std::map<std::string, std::vector<std::string>> groups{
      {"hands", {"hand", "glove"}},
      {"arms", {"arm", "hand", "glove"}},
      {"legs", {"leg", "foot", "feet"}},
      {"hair", {"hair"}},
      {"face", {"face", "lip", "teeth", "tongue", "sunglasses"}}};
  return groups;
}
}  // namespace

std::vector<int> selectLabels(const std::vector<std::string>& names,
                              const std::vector<std::string>& selectors, const std::string& what) {
  std::vector<int> ids;
  for (const std::string& selector : selectors) {
    const std::string key = labelKey(selector);
    const size_t before = ids.size();
    for (size_t id = 0; id < names.size(); ++id) {
      const std::string label = labelKey(names[id]);
      bool hit = label == key;
      const auto group = labelGroups().find(key);
      if (group != labelGroups().end() && label != "background")
        for (const std::string& word : group->second)
          hit = hit || label.find(word) != std::string::npos;
      if (hit && std::find(ids.begin(), ids.end(), int(id)) == ids.end()) ids.push_back(int(id));
    }
    if (ids.size() == before) {
      std::string list;
      for (const auto& k : names) list += (list.empty() ? "" : ", ") + labelKey(k);
      throw Error("label '" + selector + "' is not in " + what + " (" + list +
                  "; groups: hands, arms, legs, hair, face)");
    }
  }
  return ids;
}

namespace {

// The PASCAL VOC palette: id bits spread over the colour channels' high bits.
std::array<int, 3> vocColour(int id) {
  std::array<int, 3> c{0, 0, 0};
  for (int bit = 7, k = id; k > 0; --bit, k >>= 3)
    for (int ch = 0; ch < 3; ++ch) c[ch] |= ((k >> ch) & 1) << bit;
  return c;
}

constexpr int kGrabCutBand = 12;  // pixels around a hint's edge where GrabCut may move it

cv::Mat disk(int radius) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
}

}  // namespace

std::vector<int> parsingLabelIds(const std::string& labelSet,
                                 const std::vector<std::string>& names) {
  return selectLabels(parsingLabelNames(labelSet), names, "the " + labelSet + " set");
}

std::vector<int> labelIndices(const Image& labelMap, const std::string& name) {
  const size_t n = static_cast<size_t>(labelMap.width) * labelMap.height;
  std::vector<int> ids(n, 0);
  const bool grey = labelMap.channels < 3;
  std::map<int, int> palette;  // packed colour -> id
  for (int id = 0; id < 256; ++id) {
    const auto c = vocColour(id);
    palette.emplace((c[0] << 16) | (c[1] << 8) | c[2], id);
  }
  for (size_t p = 0; p < n; ++p) {
    const float* v = &labelMap.pixels[p * labelMap.channels];
    if (grey) {
      ids[p] = static_cast<int>(std::lround(v[0] * 255));
      continue;
    }
    const int packed = (int(std::lround(v[0] * 255)) << 16) | (int(std::lround(v[1] * 255)) << 8) |
                       int(std::lround(v[2] * 255));
    const auto it = palette.find(packed);
    if (it == palette.end())
      throw Error(
          name + ": pixel (" + std::to_string(p % labelMap.width) + ", " +
          std::to_string(p / labelMap.width) +
          ") has a colour outside the PASCAL VOC palette: not a label map (or one saved lossily)");
    ids[p] = it->second;
  }
  return ids;
}

Image maskFromLabels(const Image& labelMap, const std::vector<int>& ids, const std::string& name) {
  const std::vector<int> labels = labelIndices(labelMap, name);
  Image mask = Image::make(labelMap.width, labelMap.height, 1);
  mask.storedType = PixelType::UInt8;
  for (size_t p = 0; p < labels.size(); ++p)
    mask.pixels[p] = std::find(ids.begin(), ids.end(), labels[p]) != ids.end() ? 1.0f : 0.0f;
  return mask;
}

Image maskFromImage(const Image& image, float threshold) {
  Image mask = Image::make(image.width, image.height, 1);
  mask.storedType = PixelType::UInt8;
  float largest = 0;
  for (size_t p = 0; p < mask.pixels.size(); ++p) {
    const float* v = &image.pixels[p * image.channels];
    float value = v[0];
    if (image.channels == 2 || image.channels == 4)
      value = v[image.channels - 1];
    else if (image.channels == 3)
      value = rec709Luminance(v[0], v[1], v[2]);
    mask.pixels[p] = value;
    largest = std::max(largest, value);
  }
  // Many ML tools write masks as labels 0 and 1 in 8 or 16 bits: read as levels, all of it would
  // fall below any threshold and the garment would vanish.
  const bool integer =
      image.storedType == PixelType::UInt8 || image.storedType == PixelType::UInt16;
  if (integer && largest > 0 && largest <= 1.5f / 255) threshold = largest / 2;
  for (float& value : mask.pixels) value = value > threshold ? 1.0f : 0.0f;
  return mask;
}

Image maskFromScreen(const Image& frame, const std::string& screen, float margin) {
  if (screen != "green" && screen != "blue")
    throw Error("screen '" + screen + "' is unknown (use green or blue)");
  if (frame.channels < 3) throw Error("a screen key needs a colour frame");
  const int key = screen == "green" ? 1 : 2, a = 0, b = screen == "green" ? 2 : 1;
  Image mask = Image::make(frame.width, frame.height, 1);
  mask.storedType = PixelType::UInt8;
  for (size_t p = 0; p < mask.pixels.size(); ++p) {
    const float* v = &frame.pixels[p * frame.channels];
    mask.pixels[p] = v[key] - std::max(v[a], v[b]) > margin ? 0.0f : 1.0f;
  }
  return mask;
}

std::vector<int> densePoseParts(const std::vector<std::string>& names) {
  static const std::map<std::string, std::vector<int>> groups{{"torso", {1, 2}},
                                                              {"hands", {3, 4}},
                                                              {"feet", {5, 6}},
                                                              {"upper-legs", {7, 8, 9, 10}},
                                                              {"lower-legs", {11, 12, 13, 14}},
                                                              {"upper-arms", {15, 16, 17, 18}},
                                                              {"lower-arms", {19, 20, 21, 22}},
                                                              {"head", {23, 24}}};
  std::vector<int> parts;
  for (const std::string& name : names) {
    const auto it = groups.find(name);
    if (it == groups.end())
      throw Error("body part '" + name +
                  "' is unknown (use torso, upper-arms, lower-arms, hands, upper-legs, "
                  "lower-legs, feet, head)");
    parts.insert(parts.end(), it->second.begin(), it->second.end());
  }
  return parts;
}

Image maskFromDensePose(const DensePoseIuv& iuv, const std::vector<int>& parts) {
  Image mask = Image::make(iuv.width, iuv.height, 1);
  mask.storedType = PixelType::UInt8;
  for (size_t p = 0; p < iuv.part.size(); ++p)
    mask.pixels[p] =
        std::find(parts.begin(), parts.end(), iuv.part[p]) != parts.end() ? 1.0f : 0.0f;
  return mask;
}

Image grabCutMask(const Image& frame, const std::array<int, 4>& rect, const Image* hint,
                  const Image* sureBackground, int iterations) {
  cv::Mat bgr(frame.height, frame.width, CV_8UC3);
  for (int y = 0; y < frame.height; ++y)
    for (int x = 0; x < frame.width; ++x)
      for (int c = 0; c < 3; ++c)
        bgr.at<cv::Vec3b>(y, x)[2 - c] = static_cast<uint8_t>(std::lround(
            std::clamp(frame.at(x, y, std::min(c, frame.channels - 1)), 0.0f, 1.0f) * 255));
  cv::Rect box(rect[0], rect[1], rect[2], rect[3]);
  box &= cv::Rect(0, 0, frame.width, frame.height);
  if (box.area() <= 0) throw Error("GrabCut: the rectangle lies outside the frame");
  cv::Mat labels(frame.height, frame.width, CV_8U, cv::Scalar(cv::GC_BGD)), background, foreground;
  labels(box).setTo(cv::GC_PR_FGD);
  if (hint) {
    // Refine the hint's edge: sure inside its eroded core, sure background beyond a band around it.
    const cv::Mat h = maskMatrix(*hint);
    cv::Mat sure, band;
    cv::erode(h, sure, disk(3));
    cv::dilate(h, band, disk(kGrabCutBand));
    labels.setTo(cv::GC_BGD);
    labels.setTo(cv::GC_PR_BGD, band > 0);
    labels.setTo(cv::GC_PR_FGD, h > 0);
    labels.setTo(cv::GC_FGD, sure > 0);
    cv::Mat outside(frame.height, frame.width, CV_8U, cv::Scalar(255));
    outside(box).setTo(0);
    labels.setTo(cv::GC_BGD, outside);
  }
  if (sureBackground) labels.setTo(cv::GC_BGD, maskMatrix(*sureBackground) > 0);
  cv::grabCut(bgr, labels, box, background, foreground, iterations, cv::GC_INIT_WITH_MASK);
  cv::Mat garment = (labels == cv::GC_FGD) | (labels == cv::GC_PR_FGD);
  return maskImage(garment);
}

Image cleanMask(const Image& mask, const MaskCleanup& cleanup) {
  cv::Mat m = maskMatrix(mask);
  if (cleanup.fillHoles) {
    // Background reachable from the border stays; every other background pixel is a hole.
    cv::Mat padded;
    cv::copyMakeBorder(m, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
    cv::floodFill(padded, cv::Point(0, 0), 128);
    cv::Mat inner = padded(cv::Rect(1, 1, m.cols, m.rows));
    m = (inner != 128);
  }
  if (cleanup.largestOnly) {
    cv::Mat components, stats, centroids;
    const int n = cv::connectedComponentsWithStats(m, components, stats, centroids, 8);
    int best = 0, bestArea = 0;
    for (int k = 1; k < n; ++k)
      if (stats.at<int>(k, cv::CC_STAT_AREA) > bestArea)
        best = k, bestArea = stats.at<int>(k, cv::CC_STAT_AREA);
    m = best ? (components == best) : cv::Mat::zeros(m.size(), CV_8U);
  }
  if (cleanup.grow > 0) cv::dilate(m, m, disk(cleanup.grow));
  if (cleanup.shrink > 0) cv::erode(m, m, disk(cleanup.shrink));
  Image out = maskImage(m);
  if (cleanup.feather > 0) {
    // Soft inside the garment: the distance to the outside, ramped over `feather` pixels.
    cv::Mat distance;
    cv::distanceTransform(m, distance, cv::DIST_L2, 3);
    for (int y = 0; y < m.rows; ++y)
      for (int x = 0; x < m.cols; ++x)
        out.at(x, y) =
            static_cast<float>(std::min(1.0, distance.at<float>(y, x) / cleanup.feather));
  }
  return out;
}

Image intersectMasks(const Image& a, const Image& b) {
  if (!a.sameSize(b)) throw Error("masks of different sizes cannot be combined");
  Image out = a;
  for (size_t p = 0; p < out.pixels.size(); ++p) out.pixels[p] = a.pixels[p] * b.pixels[p];
  return out;
}

cv::Mat maskMatrix(const Image& mask) {
  cv::Mat m(mask.height, mask.width, CV_8U);
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x) m.at<uint8_t>(y, x) = mask.at(x, y) >= 0.5f ? 255 : 0;
  return m;
}

Image maskImage(const cv::Mat& matrix) {
  Image mask = Image::make(matrix.cols, matrix.rows, 1);
  mask.storedType = PixelType::UInt8;
  for (int y = 0; y < matrix.rows; ++y)
    for (int x = 0; x < matrix.cols; ++x) mask.at(x, y) = matrix.at<uint8_t>(y, x) / 255.0f;
  return mask;
}

cv::Mat signedEdgeDistance(const cv::Mat& inside) {
  cv::Mat toOutside, toInside;
  cv::distanceTransform(inside, toOutside, cv::DIST_L2, 3);
  cv::distanceTransform(255 - inside, toInside, cv::DIST_L2, 3);
  return toOutside - toInside;
}

}  // namespace weft
