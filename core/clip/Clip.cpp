#include "clip/Clip.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "common/Error.h"
#include "common/Parallel.h"
#include "io/FlowIO.h"
#include "io/ImageIO.h"
#include "io/VideoReader.h"

namespace fs = std::filesystem;

namespace weft {

const char* layerFolder(ClipLayer layer) {
  switch (layer) {
    case ClipLayer::Mask:
      return "masks";
    case ClipLayer::Normals:
      return "normals";
    case ClipLayer::DensePose:
      return "densepose";
    case ClipLayer::FlowForward:
      return "flow/fwd";
    case ClipLayer::FlowBackward:
      return "flow/bwd";
    case ClipLayer::Holdout:
      return "holdout";
  }
  return "";
}

const std::vector<ClipLayer>& allClipLayers() {
  static const std::vector<ClipLayer> layers{ClipLayer::Mask,         ClipLayer::Normals,
                                             ClipLayer::DensePose,    ClipLayer::FlowForward,
                                             ClipLayer::FlowBackward, ClipLayer::Holdout};
  return layers;
}

void writeVideoClip(const fs::path& video, const fs::path& folder) {
  const VideoReader reader(video);  // names the video when it cannot be decoded
  ClipSettings settings;
  settings.fps = reader.fps();
  settings.sourceVideo = fs::absolute(video).lexically_normal().string();
  fs::create_directories(folder);
  writeClipSettings(folder / "clip.json", settings);
}

bool isAssetLayer(ClipLayer layer) {
  return layer != ClipLayer::FlowForward && layer != ClipLayer::FlowBackward;
}

std::string clipColorSpaceOrigin(const Clip& clip) {
  return (clip.hasSettingsFile() ? "clip.json of " : "the default of clip.json, of ") +
         clip.folder().string();
}

std::string frameFileName(int number, const std::string& extension) {
  char digits[16];
  std::snprintf(digits, sizeof digits, "%06d", number);
  return digits + extension;
}

std::map<int, fs::path> numberedImageFiles(const fs::path& folder, const std::string& extension) {
  std::map<int, fs::path> files;
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return files;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (!entry.is_regular_file()) continue;
    const fs::path& path = entry.path();
    const std::string stem = path.stem().string();
    if (stem.empty() || stem[0] == '.') continue;  // hidden and temporary files
    if (extension.empty() ? !isImageFile(path) : path.extension() != extension) continue;
    size_t digits = stem.size();
    while (digits > 0 && std::isdigit(static_cast<unsigned char>(stem[digits - 1]))) --digits;
    if (digits == stem.size() || stem.size() - digits > 9) continue;
    files.emplace(std::stoi(stem.substr(digits)), path);
  }
  return files;
}

Clip Clip::open(const fs::path& folder, const fs::path& assets) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw Error(folder.string() + ": not a clip folder");
  Clip clip;
  clip.folder_ = folder;
  clip.assets_ = assets;
  const fs::path settingsPath = folder / "clip.json";
  if (fs::exists(settingsPath, ec)) {
    clip.settings_ = readClipSettings(settingsPath);
    clip.hasSettingsFile_ = true;
  }
  if (!clip.settings_.sourceVideo.empty()) {
    clip.video_ = std::make_shared<VideoReader>(folder / clip.settings_.sourceVideo);
    for (int i = 0; i < clip.video_->frameCount(); ++i) clip.frameNumbers_.push_back(i);
    clip.width_ = clip.video_->width();
    clip.height_ = clip.video_->height();
  } else {
    clip.framePaths_ = numberedImageFiles(folder / "frames");
    if (clip.framePaths_.empty()) {
      throw Error(folder.string() +
                  ": no frames (expected numbered images in frames/ or a source_video in "
                  "clip.json)");
    }
    for (const auto& [number, path] : clip.framePaths_) clip.frameNumbers_.push_back(number);
    const ImageInfo info = readImageInfo(clip.framePaths_.begin()->second);
    clip.width_ = info.width;
    clip.height_ = info.height;
  }
  if (!assets.empty()) clip.settings_.normals = NormalConvention{};
  for (ClipLayer layer : allClipLayers())
    clip.layers_[layer] =
        numberedImageFiles(clip.layerDirectory(layer), isAssetLayer(layer) ? "" : ".flo");
  return clip;
}

fs::path Clip::layerDirectory(ClipLayer layer) const {
  return (assets_.empty() || !isAssetLayer(layer) ? folder_ : assets_) / layerFolder(layer);
}

fs::path Clip::framePath(int i) const {
  if (video_) return {};
  return framePaths_.at(frameNumber(i));
}

fs::path Clip::layerPath(ClipLayer layer, int i) const {
  if (i < 0 || i >= frameCount()) return {};
  const auto& files = layers_.at(layer);
  const auto it = files.find(frameNumber(i));
  return it == files.end() ? fs::path() : it->second;
}

int Clip::layerCount(ClipLayer layer) const {
  int count = 0;
  for (int i = 0; i < frameCount(); ++i) count += has(layer, i) ? 1 : 0;
  return count;
}

std::vector<fs::path> Clip::strayLayerFiles(ClipLayer layer) const {
  std::vector<fs::path> stray;
  for (const auto& [number, path] : layers_.at(layer)) {
    if (!std::binary_search(frameNumbers_.begin(), frameNumbers_.end(), number))
      stray.push_back(path);
  }
  return stray;
}

std::vector<std::string> Clip::groundTruthLayers() const {
  std::vector<std::string> names;
  std::error_code ec;
  for (const char* name : {"uv", "albedo", "shading", "flow", "occlusion"})
    if (fs::is_directory(folder_ / "gt" / name, ec)) names.emplace_back(name);
  return names;
}

fs::path Clip::requireLayer(ClipLayer layer, int i) const {
  if (i < 0 || i >= frameCount())
    throw Error(folder_.string() + ": frame " + std::to_string(i) +
                " is out of range (the clip has " + std::to_string(frameCount()) + " frames)");
  fs::path path = layerPath(layer, i);
  if (path.empty()) {
    throw Error(folder_.string() + ": frame " + std::to_string(frameNumber(i)) +
                " has no file in " +
                (assets_.empty() || !isAssetLayer(layer) ? std::string(layerFolder(layer))
                                                         : layerDirectory(layer).string()) +
                "/");
  }
  return path;
}

void Clip::checkSize(const fs::path& path, int width, int height) const {
  if (width != width_ || height != height_) {
    throw Error(path.string() + ": is " + std::to_string(width) + "x" + std::to_string(height) +
                ", but the clip's frames are " + std::to_string(width_) + "x" +
                std::to_string(height_));
  }
}

Image Clip::frame(int i, Image storage) const {
  if (i < 0 || i >= frameCount())
    throw Error(folder_.string() + ": frame " + std::to_string(i) +
                " is out of range (the clip has " + std::to_string(frameCount()) + " frames)");
  if (video_) return video_->frame(i);
  const fs::path path = framePath(i);
  Image image = readImage(path, std::move(storage));
  checkSize(path, image.width, image.height);
  if (image.channels < 3) {  // grey frames become RGB so that every stage sees colour
    Image rgb = Image::make(image.width, image.height, 3);
    rgb.storedType = image.storedType;
    for (size_t p = 0; p < static_cast<size_t>(image.width) * image.height; ++p)
      for (int c = 0; c < 3; ++c) rgb.pixels[3 * p + c] = image.pixels[p * image.channels];
    return rgb;
  }
  return image;
}

namespace {
Image firstChannel(Image image) {
  if (image.channels == 1) return image;
  Image out = Image::make(image.width, image.height, 1);
  out.storedType = image.storedType;
  for (size_t p = 0; p < out.pixels.size(); ++p) out.pixels[p] = image.pixels[p * image.channels];
  return out;
}
}  // namespace

Image Clip::readMatte(ClipLayer layer, int i, Image storage) const {
  const fs::path path = requireLayer(layer, i);
  Image image = readImage(path, std::move(storage));
  checkSize(path, image.width, image.height);
  return firstChannel(std::move(image));
}

Image Clip::mask(int i, Image storage) const {
  return readMatte(ClipLayer::Mask, i, std::move(storage));
}

Image Clip::holdout(int i, Image storage) const {
  return readMatte(ClipLayer::Holdout, i, std::move(storage));
}

Image Clip::normals(int i, Image storage) const {
  const fs::path path = requireLayer(ClipLayer::Normals, i);
  Image image = readImage(path, std::move(storage));
  checkSize(path, image.width, image.height);
  if (image.channels < 3)
    throw Error(path.string() + ": normal maps need 3 channels, this has " +
                std::to_string(image.channels));
  const bool encoded =
      image.storedType == PixelType::UInt8 || image.storedType == PixelType::UInt16;
  // Three channels are decoded in place; a fourth is dropped into a new image.
  const bool inPlace = image.channels == 3;
  Image n = inPlace ? std::move(image) : Image::make(image.width, image.height, 3);
  const Image& stored = inPlace ? n : image;
  std::atomic<size_t> bad{0};
  parallelRows(n.height, [&](int first, int last) {
    size_t badHere = 0;
    for (size_t p = size_t(first) * n.width; p < size_t(last) * n.width; ++p) {
      for (int c = 0; c < 3; ++c) {
        float v = stored.pixels[p * stored.channels + c];
        if (encoded) v = 2.0f * v - 1.0f;
        if (!std::isfinite(v)) ++badHere;
        n.pixels[3 * p + c] = v;
      }
    }
    bad += badHere;
  });
  n.storedType = PixelType::Float;
  if (bad.load() > 0)
    throw Error(path.string() + ": " + std::to_string(bad.load()) +
                " normal components are NaN or infinite");
  return n;
}

DensePoseIuv Clip::densePose(int i) const {
  const fs::path path = requireLayer(ClipLayer::DensePose, i);
  DensePoseIuv iuv = readDensePose(path);
  checkSize(path, iuv.width, iuv.height);
  return iuv;
}

Image Clip::readFlowLayer(ClipLayer layer, int i) const {
  const fs::path path = requireLayer(layer, i);
  Image flow = readFlow(path);
  checkSize(path, flow.width, flow.height);
  return flow;
}

Image Clip::forwardFlow(int i) const {
  return readFlowLayer(ClipLayer::FlowForward, i);
}

Image Clip::backwardFlow(int i) const {
  return readFlowLayer(ClipLayer::FlowBackward, i);
}

int lastFrameOf(const Clip& clip, int first, int last) {
  const int n = clip.frameCount();
  const int end = last < 0 ? n - 1 : last;
  if (last >= 0 && first > last)
    throw Error(clip.folder().string() + ": frame range " + std::to_string(first) + "-" +
                std::to_string(end) + " is reversed (write the first frame first)");
  if (first < 0 || end >= n || first > end)
    throw Error(clip.folder().string() + ": frame range " + std::to_string(first) + "-" +
                std::to_string(end) + " is outside the clip's 0-" + std::to_string(n - 1));
  return end;
}

}  // namespace weft
