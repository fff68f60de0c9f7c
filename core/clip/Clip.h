#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "clip/ClipSettings.h"
#include "io/DensePose.h"
#include "io/Image.h"

namespace weft {

class VideoReader;

//! The per-frame inputs a clip folder can hold beside its frames (docs/clip-format.md).
enum class ClipLayer { Mask, Normals, DensePose, FlowForward, FlowBackward, Holdout };

//! The sub-folder of a clip that holds a layer, e.g. "masks" or "flow/fwd".
const char* layerFolder(ClipLayer layer);
//! All layers, in the order the clip format lists them.
const std::vector<ClipLayer>& allClipLayers();
//! The layers an artist makes for a clip (masks, normals, DensePose, holdouts), which a project's
//! asset folder holds instead of the clip folder; the flow stays a cache of the frames.
bool isAssetLayer(ClipLayer layer);

//! A clip folder opened for reading: frames from an image sequence or a video with random access
//! to frame i, and the layers that exist for each frame. Every read checks what it returns and
//! throws weft::Error naming the file and the problem.
class Clip {
 public:
  //! Opens a clip folder; throws weft::Error when it has no frames or its clip.json is malformed.
  //! With an asset folder (a project's), the asset layers are read from there only, and normals
  //! there are in Weft's own convention (settings().normals says so).
  static Clip open(const std::filesystem::path& folder, const std::filesystem::path& assets = {});

  const std::filesystem::path& folder() const { return folder_; }
  //! The asset folder the clip was opened with ("" when its layers are its own).
  const std::filesystem::path& assetFolder() const { return assets_; }
  //! The folder a layer is read from and written to: in the asset folder or the clip folder.
  std::filesystem::path layerDirectory(ClipLayer layer) const;
  const ClipSettings& settings() const { return settings_; }
  //! False when the folder had no clip.json and defaults are in use.
  bool hasSettingsFile() const { return hasSettingsFile_; }
  int frameCount() const { return static_cast<int>(frameNumbers_.size()); }
  int width() const { return width_; }
  int height() const { return height_; }
  //! The number in frame i's file name (i for a video).
  int frameNumber(int i) const { return frameNumbers_.at(i); }
  //! True when frames come from a video file rather than frames/.
  bool isVideo() const { return video_ != nullptr; }
  //! The image file of frame i (empty for a video).
  std::filesystem::path framePath(int i) const;

  //! The file of a layer for frame i, or an empty path when it has none.
  std::filesystem::path layerPath(ClipLayer layer, int i) const;
  bool has(ClipLayer layer, int i) const { return !layerPath(layer, i).empty(); }
  //! How many frames have this layer.
  int layerCount(ClipLayer layer) const;
  //! Files of a layer whose number matches no frame.
  std::vector<std::filesystem::path> strayLayerFiles(ClipLayer layer) const;
  //! Ground-truth sub-folders present under gt/ (synthetic clips): "uv", "albedo", ...
  std::vector<std::string> groundTruthLayers() const;

  // The layers of frame i read from files are made in `storage`'s memory (readImage).

  //! Frame i as stored (RGB, display-encoded in settings().colorSpace).
  Image frame(int i, Image storage = {}) const;
  //! Garment mask of frame i, one channel in [0, 1]; >= 0.5 is garment.
  Image mask(int i, Image storage = {}) const;
  //! Unit normals of frame i, 3 channels in the clip's convention; integer files decode as 2c - 1.
  //! Throws when any normal is NaN or infinite.
  Image normals(int i, Image storage = {}) const;
  DensePoseIuv densePose(int i) const;
  //! Flow from frame i to i + 1, 2 channels in pixels.
  Image forwardFlow(int i) const;
  //! Flow from frame i to i - 1, 2 channels in pixels.
  Image backwardFlow(int i) const;
  //! Occluder mask of frame i (1 = something in front of the garment), one channel.
  Image holdout(int i, Image storage = {}) const;

 private:
  Clip() = default;
  std::filesystem::path requireLayer(ClipLayer layer, int i) const;
  void checkSize(const std::filesystem::path& path, int width, int height) const;
  Image readMatte(ClipLayer layer, int i, Image storage) const;  // one channel, the clip's size
  Image readFlowLayer(ClipLayer layer, int i) const;             // .flo, the clip's size

  std::filesystem::path folder_;
  std::filesystem::path assets_;
  ClipSettings settings_;
  bool hasSettingsFile_ = false;
  std::vector<int> frameNumbers_;
  std::map<int, std::filesystem::path> framePaths_;
  std::shared_ptr<VideoReader> video_;
  std::map<ClipLayer, std::map<int, std::filesystem::path>> layers_;
  int width_ = 0;
  int height_ = 0;
};

//! Makes `folder` a clip of `video`: a clip.json naming it (by its absolute path) with its frame
//! rate, so that frames are decoded from the video and nothing is copied. Throws weft::Error naming
//! the video when it cannot be opened.
void writeVideoClip(const std::filesystem::path& video, const std::filesystem::path& folder);

//! The file name the clip format gives frame number `number`: "000012" + extension.
std::string frameFileName(int number, const std::string& extension);

//! The last index of the frame range first-last of a job (-1: the clip's last frame); throws
//! weft::Error naming the clip when the range is empty or leaves the clip.
int lastFrameOf(const Clip& clip, int first, int last);

//! Where a clip's colour space comes from, for messages: "clip.json of FOLDER" (or "the default of
//! clip.json" when the clip has no such file).
std::string clipColorSpaceOrigin(const Clip& clip);

//! The numbered image files in a folder, by the number their name ends with ("000012.png" -> 12).
std::map<int, std::filesystem::path> numberedImageFiles(const std::filesystem::path& folder,
                                                        const std::string& extension = "");

}  // namespace weft
