#include "ingest/Import.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "clip/Clip.h"
#include "clip/ClipSettings.h"
#include "common/AtomicFile.h"
#include "common/Error.h"
#include "io/DensePose.h"
#include "io/ImageIO.h"
#include "io/SequencePattern.h"
#include "io/VideoReader.h"
#include "io/VideoWriter.h"

namespace fs = std::filesystem;

namespace weft {

namespace {

constexpr double kAspectTolerance =
    0.02;                         // a layer this close to the frames' aspect is resized to them
constexpr double kImageFps = 25;  // frames from images, unless told

// The frames of a source, by index.
class FrameSource {
 public:
  explicit FrameSource(const fs::path& source) {
    if (VideoWriter::isVideoFile(source)) {
      video_ = std::make_unique<VideoReader>(source);
      count_ = video_->frameCount();
      return;
    }
    if (fs::is_directory(source)) {
      for (const auto& entry : fs::directory_iterator(source))
        if (entry.is_regular_file() && isImageFile(entry.path())) files_.push_back(entry.path());
      std::sort(files_.begin(), files_.end());
      if (files_.empty()) throw Error(source.string() + ": the folder holds no images");
    } else if (const auto pattern = SequencePattern::parse(source.string())) {
      const fs::path folder = pattern->path(0).parent_path();
      std::vector<std::pair<int, fs::path>> numbered;
      if (fs::is_directory(folder.empty() ? fs::path(".") : folder))
        for (const auto& entry : fs::directory_iterator(folder.empty() ? fs::path(".") : folder)) {
          const fs::path file = folder.empty() ? entry.path().filename() : entry.path();
          if (const auto number = pattern->numberOf(file)) numbered.emplace_back(*number, file);
        }
      std::sort(numbered.begin(), numbered.end());
      for (const auto& [number, file] : numbered) files_.push_back(file);
      if (files_.empty()) throw Error(source.string() + ": no files match the sequence pattern");
    } else {
      if (!fs::exists(source)) throw Error(source.string() + ": no such file");
      if (!isImageFile(source))
        throw Error(source.string() + ": neither a video, an image, a folder nor a #### pattern");
      files_.push_back(source);
    }
    count_ = static_cast<int>(files_.size());
  }

  int count() const { return count_; }
  double fps() const { return video_ ? video_->fps() : 0; }
  bool isVideo() const { return video_ != nullptr; }
  std::string nameOf(int i) const {
    return video_ ? video_->path().string() + " frame " + std::to_string(i) : files_[i].string();
  }
  Image frame(int i) { return video_ ? video_->frame(i) : readImage(files_[i]); }
  fs::path videoPath() const { return video_ ? video_->path() : fs::path(); }

 private:
  std::unique_ptr<VideoReader> video_;
  std::vector<fs::path> files_;
  int count_ = 0;
};

Image fromMat(const cv::Mat& m, PixelType type) {
  Image image = Image::make(m.cols, m.rows, m.channels());
  image.storedType = type;
  std::copy(m.ptr<float>(), m.ptr<float>() + image.pixels.size(), image.pixels.begin());
  return image;
}

cv::Mat toMat(Image& image) {
  return cv::Mat(image.height, image.width, CV_32FC(image.channels), image.pixels.data());
}

Image cropped(Image image, const std::array<int, 4>& crop, const std::string& name) {
  if (crop[2] <= 0) return image;
  const cv::Rect box(crop[0], crop[1], crop[2], crop[3]);
  if (box.x < 0 || box.y < 0 || box.height <= 0 || box.x + box.width > image.width ||
      box.y + box.height > image.height)
    throw Error(name + ": the crop " + std::to_string(crop[0]) + "," + std::to_string(crop[1]) +
                "," + std::to_string(crop[2]) + "," + std::to_string(crop[3]) +
                " does not fit in its " + std::to_string(image.width) + "x" +
                std::to_string(image.height));
  return fromMat(toMat(image)(box).clone(), image.storedType);
}

// Area averaging for pictures and normals; nearest for labels, masks and DensePose, whose values
// must not blend.
Image resized(Image image, int width, int height, bool nearest) {
  if (image.width == width && image.height == height) return image;
  cv::Mat out;
  cv::resize(toMat(image), out, cv::Size(width, height), 0, 0,
             nearest ? cv::INTER_NEAREST : cv::INTER_AREA);
  return fromMat(out.reshape(image.channels), image.storedType);
}

}  // namespace

std::array<int, 4> parseRectangle(const std::string& text, const std::string& what) {
  std::array<int, 4> r{0, 0, 0, 0};
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d,%d,%d,%d%c", &r[0], &r[1], &r[2], &r[3], &tail) != 4 ||
      r[2] <= 0 || r[3] <= 0)
    throw Error(what + " needs X,Y,W,H (pixels, W and H positive), not '" + text + "'");
  return r;
}

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream list(text);
  for (std::string item; std::getline(list, item, ',');)
    if (!item.empty()) items.push_back(item);
  return items;
}

SourcePreview previewSource(const fs::path& source, int index) {
  FrameSource frames(source);
  SourcePreview preview{frames.count(), frames.fps(), {}};
  preview.frame = frames.frame(std::clamp(index, 0, frames.count() - 1));
  return preview;
}

ImportReport runImport(const fs::path& source, const fs::path& clipFolder,
                       const ImportSettings& settings, const ColorConfig& colors,
                       const ProgressSink& progress, const fs::path& assets) {
  const std::string folder = nameOf(settings.layer);
  if (settings.layer == ImportLayer::Frames)
    colors.requireColorSpace(settings.colorSpace, "the import's colour space");
  if (settings.step < 1) throw Error("import: --step must be at least 1");
  FrameSource frames(source);
  const int last =
      settings.end < 0 ? frames.count() - 1 : std::min(settings.end, frames.count() - 1);
  if (settings.start < 0 || settings.start > last)
    throw Error(source.string() + ": has " + std::to_string(frames.count()) + " frames; --start " +
                std::to_string(settings.start) + " is outside them");
  std::vector<int> picked;
  for (int i = settings.start; i <= last; i += settings.step) picked.push_back(i);

  ImportReport report;
  const bool makingClip = settings.layer == ImportLayer::Frames;
  std::unique_ptr<Clip> clip;
  if (makingClip) {
    if (fs::exists(clipFolder / "frames") && !fs::is_empty(clipFolder / "frames"))
      throw Error(clipFolder.string() + ": already has frames; import into a new folder");
  } else {
    clip = std::make_unique<Clip>(Clip::open(clipFolder, assets));
    if (static_cast<int>(picked.size()) != clip->frameCount())
      throw Error(source.string() + ": gives " + std::to_string(picked.size()) +
                  " frames, but the clip has " + std::to_string(clip->frameCount()) +
                  " (pick as many: weft-cli import's --start, --end and --step, or a source of "
                  "the clip's length)");
    report.width = clip->width(), report.height = clip->height();
  }
  const std::vector<int> labelIds = settings.labels.empty()
                                        ? std::vector<int>{}
                                        : parsingLabelIds(settings.labelSet, settings.labels);
  const bool haveMasks = clip && clip->layerCount(ClipLayer::Mask) >= clip->frameCount();

  const fs::path layerRoot = makingClip || assets.empty() ? clipFolder : assets;
  removeStaleTemporaries((layerRoot / folder).parent_path());
  StagedFolder writer(layerRoot / folder);
  bool warnedResize = false;
  bool anyGarment = false;
  cv::Size firstSize;
  for (size_t k = 0; k < picked.size(); ++k) {
    reportProgress(progress, double(k) / picked.size(),
                   "importing " + folder + ": frame " + std::to_string(k + 1) + " of " +
                       std::to_string(picked.size()));
    const std::string name = frames.nameOf(picked[k]);
    Image image = cropped(frames.frame(picked[k]), settings.crop, name);
    if (makingClip) {
      int w = image.width, h = image.height;
      if (settings.maxSize > 0 && std::max(w, h) > settings.maxSize) {
        const double scale = double(settings.maxSize) / std::max(w, h);
        w = std::max(1, int(std::lround(w * scale))), h = std::max(1, int(std::lround(h * scale)));
      }
      if (k == 0)
        report.width = w, report.height = h, firstSize = cv::Size(image.width, image.height);
      if (w != report.width || h != report.height)
        throw Error(name + ": is " + std::to_string(image.width) + "x" +
                    std::to_string(image.height) + ", but " + frames.nameOf(picked[0]) + " is " +
                    std::to_string(firstSize.width) + "x" + std::to_string(firstSize.height) +
                    ": a clip's frames share one size");
      image = resized(std::move(image), w, h, false);
      const bool deep = image.storedType == PixelType::Half || image.storedType == PixelType::Float;
      if (image.channels == 4 ||
          image.channels == 2) {  // the clip's frames are RGB; an alpha is a mask to import
        Image rgb = Image::make(image.width, image.height, 3);
        for (size_t p = 0; p < rgb.pixels.size() / 3; ++p)
          for (int c = 0; c < 3; ++c)
            rgb.pixels[3 * p + c] =
                image.pixels[p * image.channels + std::min(c, image.channels - 2)];
        rgb.storedType = image.storedType;
        image = std::move(rgb);
      }
      writeImage(writer.path() / frameFileName(int(k), deep ? ".exr" : ".png"), image,
                 deep ? PixelType::Half : image.storedType, colors.label(settings.colorSpace));
      continue;
    }
    // A layer: the same size as the frames, or resized to them when only the resolution differs.
    if (image.width != report.width || image.height != report.height) {
      const double aspect = double(image.width) / image.height,
                   target = double(report.width) / report.height;
      if (std::abs(aspect / target - 1) > kAspectTolerance)
        throw Error(name + ": is " + std::to_string(image.width) + "x" +
                    std::to_string(image.height) + ", but the clip's frames are " +
                    std::to_string(report.width) + "x" + std::to_string(report.height) +
                    " (another aspect ratio: crop it with --crop)");
      if (!warnedResize)
        report.warnings.push_back(name + ": is " + std::to_string(image.width) + "x" +
                                  std::to_string(image.height) + "; resized to the clip's " +
                                  std::to_string(report.width) + "x" +
                                  std::to_string(report.height));
      warnedResize = true;
      image = resized(std::move(image), report.width, report.height,
                      settings.layer != ImportLayer::Normals);
    }
    const std::string file = frameFileName(
        clip->frameNumber(int(k)), settings.layer == ImportLayer::Normals ? ".exr" : ".png");
    if (settings.layer == ImportLayer::Masks || settings.layer == ImportLayer::Holdout) {
      Image mask = !labelIds.empty()          ? maskFromLabels(image, labelIds, name)
                   : !settings.screen.empty() ? maskFromScreen(image, settings.screen)
                                              : maskFromImage(image, settings.threshold);
      if (settings.cleanup.any()) mask = cleanMask(mask, settings.cleanup);
      for (float m : mask.pixels) anyGarment = anyGarment || m >= 0.5f;
      writeImage(writer.path() / file, mask, PixelType::UInt8);
    } else if (settings.layer == ImportLayer::DensePose) {
      writeDensePose(writer.path() / file, densePoseFromImage(image, name));
    } else {
      const Image mask = haveMasks ? clip->mask(int(k)) : Image();
      Image n = decodeNormals(image, settings.normals, haveMasks ? &mask : nullptr, name,
                              report.warnings);
      if (haveMasks)
        for (const std::string& w : checkNormalConvention(n, mask, name))
          report.warnings.push_back(w);
      writeImage(writer.path() / file, n, PixelType::Float, ColorLabel::data());
    }
  }
  // Empty masks on every frame are a reading gone wrong, not a garment: the clip keeps its own.
  if (settings.layer == ImportLayer::Masks && !anyGarment)
    throw Error(source.string() +
                ": every imported mask is empty (nothing above the threshold, the labels or the "
                "key); the clip's masks were left as they were");
  // A clip's settings before its frames: a kill between the two leaves a folder that the next
  // import of frames takes (it has no frames), never frames without their settings.
  if (makingClip) {
    ClipSettings clipSettings;
    clipSettings.fps = settings.fps > 0
                           ? settings.fps
                           : (frames.isVideo() ? frames.fps() : kImageFps) / settings.step;
    clipSettings.colorSpace = settings.colorSpace;
    if (frames.isVideo()) {
      clipSettings.audio.file = fs::absolute(frames.videoPath()).lexically_normal().string();
      clipSettings.audio.startSeconds = settings.start / frames.fps();
    }
    writeClipSettings(clipFolder / "clip.json", clipSettings);
  }
  writer.commit();
  if (settings.layer == ImportLayer::Normals &&
      assets.empty()) {  // an asset folder's are in this convention anyway
    ClipSettings clipSettings = clip->settings();
    clipSettings.normals = NormalConvention{};  // written in Weft's own convention
    writeClipSettings(clipFolder / "clip.json", clipSettings);
  }
  report.frames = static_cast<int>(picked.size());
  reportProgress(progress, 1.0,
                 "imported " + std::to_string(report.frames) + " frames into " +
                     (layerRoot / folder).string());
  return report;
}

}  // namespace weft
