#include "io/FlowIO.h"

#include <cstring>
#include <opencv2/video/tracking.hpp>

#include "common/AtomicFile.h"
#include "common/Error.h"

namespace fs = std::filesystem;

namespace weft {

Image readFlow(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path.string() + ": file not found");
  const cv::Mat flow = cv::readOpticalFlow(path.string());
  if (flow.empty() || flow.type() != CV_32FC2)
    throw Error(path.string() + ": not a valid Middlebury .flo file (bad header or truncated)");
  Image image = Image::make(flow.cols, flow.rows, 2);
  for (int y = 0; y < flow.rows; ++y)
    std::memcpy(&image.at(0, y), flow.ptr<float>(y), sizeof(float) * 2 * flow.cols);
  return image;
}

void writeFlow(const fs::path& path, const Image& flow) {
  if (flow.channels != 2) throw Error(path.string() + ": flow must have 2 channels");
  const cv::Mat mat(flow.height, flow.width, CV_32FC2, const_cast<float*>(flow.pixels.data()));
  writeAtomically(path, [&](const fs::path& temporary) {
    if (!cv::writeOpticalFlow(temporary.string(), mat))
      throw Error(path.string() + ": cannot write the flow file");
  });
}

}  // namespace weft
