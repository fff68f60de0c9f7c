#include "clip/ClipReport.h"

#include <cmath>
#include <functional>
#include <sstream>

#include "clip/Clip.h"
#include "color/ColorConfig.h"
#include "common/Error.h"
#include "io/ImageIO.h"

namespace weft {

namespace {

std::string frameList(const std::vector<int>& numbers) {
  std::ostringstream out;
  for (size_t k = 0; k < numbers.size() && k < 8; ++k) out << (k ? ", " : "") << numbers[k];
  if (numbers.size() > 8) out << " and " << numbers.size() - 8 << " more";
  return out.str();
}

}  // namespace

std::string numberingGap(const Clip& clip) {
  if (clip.isVideo()) return "";
  std::vector<int> gaps;
  for (int i = 1; i < clip.frameCount(); ++i)
    if (clip.frameNumber(i) != clip.frameNumber(i - 1) + 1) gaps.push_back(clip.frameNumber(i));
  return gaps.empty() ? "" : "frames/: numbering jumps before frame " + frameList(gaps);
}

namespace {

// Reads one layer file the way the stages will, so that the report finds what they would trip on.
void checkLayerFile(const Clip& clip, ClipLayer layer, int i, ClipReport& report) {
  switch (layer) {
    case ClipLayer::Mask: {
      const Image mask = clip.mask(i);
      size_t garment = 0;
      for (float v : mask.pixels) garment += v >= 0.5f ? 1 : 0;
      if (garment == 0)
        report.problems.push_back(clip.layerPath(layer, i).string() + ": no garment pixels");
      break;
    }
    case ClipLayer::Normals: {
      // Zero-length (or NaN) normals say nothing of the surface: the fit would read them as
      // facing nowhere. Flat normals are (0, 0, 1), not zero.
      const Image n = clip.normals(i);
      size_t usable = 0;
      for (size_t p = 0; p < n.pixels.size(); p += 3) {
        const float length = n.pixels[p] * n.pixels[p] + n.pixels[p + 1] * n.pixels[p + 1] +
                             n.pixels[p + 2] * n.pixels[p + 2];
        usable += length > 1e-6f && std::isfinite(length);
      }
      if (usable == 0)
        report.problems.push_back(clip.layerPath(layer, i).string() +
                                  ": every normal is zero or NaN (weft-cli normals --flat writes "
                                  "flat ones)");
      break;
    }
    case ClipLayer::DensePose:
      clip.densePose(i);
      break;
    case ClipLayer::FlowForward:
      clip.forwardFlow(i);
      break;
    case ClipLayer::FlowBackward:
      clip.backwardFlow(i);
      break;
    case ClipLayer::Holdout:
      clip.holdout(i);
      break;
  }
}

}  // namespace

std::string ClipReport::text() const {
  std::ostringstream out;
  for (const auto& line : facts) out << "  " << line << "\n";
  if (!missing.empty()) {
    out << "missing:\n";
    for (const auto& line : missing) out << "  " << line << "\n";
  }
  out << (problems.empty() ? "no problems found\n" : "problems:\n");
  for (const auto& line : problems) out << "  " << line << "\n";
  return out.str();
}

ClipReport inspectClip(const Clip& clip, const ColorConfig& colors) {
  ClipReport report;
  const ClipSettings& s = clip.settings();
  const int n = clip.frameCount();
  std::ostringstream frames;
  frames << "frames: " << n << " at " << clip.width() << "x" << clip.height() << ", " << s.fps
         << " fps, colour space " << s.colorSpace << ", from "
         << (clip.isVideo() ? s.sourceVideo : "frames/");
  if (!clip.isVideo() && n > 0)
    frames << " (numbers " << clip.frameNumber(0) << "-" << clip.frameNumber(n - 1) << ")";
  report.facts.push_back(frames.str());
  if (!clip.hasSettingsFile()) report.missing.push_back("clip.json (defaults are in use)");
  try {
    colors.requireColorSpace(s.colorSpace, clipColorSpaceOrigin(clip));
  } catch (const Error& e) {
    report.problems.push_back(e.what());
  }
  report.facts.push_back(std::string("normal convention: x ") +
                         (s.normals.xRight ? "right" : "left") + ", y " +
                         (s.normals.yUp ? "up" : "down") + ", z " +
                         (s.normals.zTowardsCamera ? "towards" : "away from") + " the camera");
  std::ostringstream scale;
  if (s.cmPerPixel)
    scale << "scale: " << *s.cmPerPixel << " cm per pixel";
  else
    scale << "scale: unknown (no cm_per_pixel in clip.json)";
  report.facts.push_back(scale.str());

  if (const std::string gap = numberingGap(clip); !gap.empty()) report.problems.push_back(gap);
  if (!clip.isVideo()) {
    for (int i = 0; i < n; ++i) {
      try {
        // Decoded, not only its header: a truncated frame must show here, not in the middle of
        // a render.
        const Image frame = readImage(clip.framePath(i));
        if (frame.width != clip.width() || frame.height != clip.height())
          report.problems.push_back(
              clip.framePath(i).string() + ": is " + std::to_string(frame.width) + "x" +
              std::to_string(frame.height) + ", but frame " + std::to_string(clip.frameNumber(0)) +
              " is " + std::to_string(clip.width()) + "x" + std::to_string(clip.height()));
      } catch (const Error& e) {
        report.problems.push_back(e.what());
      }
    }
  }

  for (ClipLayer layer : allClipLayers()) {
    const std::string folder = std::string(layerFolder(layer)) + "/";
    std::vector<int> absent;
    for (int i = 0; i < n; ++i) {
      if (!clip.has(layer, i)) {
        absent.push_back(clip.frameNumber(i));
        continue;
      }
      try {
        checkLayerFile(clip, layer, i, report);
      } catch (const Error& e) {
        report.problems.push_back(e.what());
      }
    }
    const int present = n - static_cast<int>(absent.size());
    const bool required = layer == ClipLayer::Mask || layer == ClipLayer::Normals;
    // The last frame has no forward flow and the first no backward flow.
    const bool flowEnd = (layer == ClipLayer::FlowForward && absent.size() == 1 &&
                          absent[0] == clip.frameNumber(n - 1)) ||
                         (layer == ClipLayer::FlowBackward && absent.size() == 1 &&
                          absent[0] == clip.frameNumber(0));
    if (present == 0) {
      if (required)
        report.missing.push_back(folder + " (needed for fitting)");
      else if (layer != ClipLayer::FlowBackward && layer != ClipLayer::Holdout)
        report.missing.push_back(folder + " (optional)");
    } else {
      report.facts.push_back(folder + ": " + std::to_string(present) + " of " + std::to_string(n) +
                             " frames");
      if (!absent.empty() && !flowEnd)
        report.problems.push_back(folder + ": missing for frames " + frameList(absent));
    }
    for (const auto& stray : clip.strayLayerFiles(layer))
      report.problems.push_back(stray.string() + ": matches no frame of the clip");
  }
  const auto truth = clip.groundTruthLayers();
  if (!truth.empty()) {
    std::string names;
    for (const auto& t : truth) names += (names.empty() ? "" : ", ") + t;
    report.facts.push_back("ground truth: " + names);
  }
  return report;
}

FitReadiness fitReadiness(const Clip& clip) {
  return {clip.frameCount(), clip.layerCount(ClipLayer::Mask), clip.layerCount(ClipLayer::Normals)};
}

std::string FitReadiness::problem() const {
  auto count = [this](int have) {
    return " (" + std::to_string(have) + " of " + std::to_string(frames) + " frames have them)";
  };
  std::string out;
  if (masks < frames)
    out = "fitting needs masks/ for every frame" + count(masks) +
          ": import them (weft-cli import SOURCE --out CLIP --as masks), estimate them (weft-cli "
          "estimate CLIP --parsing MODEL --garment LABELS) or carry painted keyframes to the "
          "other frames (weft-cli mask CLIP --propagate K1,K2)";
  if (normals < frames)
    out += (out.empty() ? "" : "; ") + std::string("fitting needs normals/ for every frame") +
           count(normals) +
           ": import them (weft-cli import SOURCE --out CLIP --as normals), estimate them "
           "(weft-cli normals CLIP --model MODEL) or write flat ones (weft-cli normals CLIP "
           "--flat)";
  return out;
}

int personHeightPixels(const Clip& clip) {
  if (!clip.has(ClipLayer::DensePose, 0)) return clip.height();
  const DensePoseIuv iuv = clip.densePose(0);
  int top = iuv.height, bottom = -1;
  for (int y = 0; y < iuv.height; ++y)
    for (int x = 0; x < iuv.width; ++x)
      if (iuv.part[iuv.index(x, y)] > 0) top = std::min(top, y), bottom = std::max(bottom, y);
  return bottom >= top ? bottom - top + 1 : clip.height();
}

}  // namespace weft
