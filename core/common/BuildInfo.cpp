#include "common/BuildInfo.h"

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/imageio.h>
#include <torch/version.h>

#include <opencv2/core/version.hpp>

namespace weft {

std::vector<std::string> libraryVersions() {
  return {"LibTorch " TORCH_VERSION, std::string("OpenCV ") + CV_VERSION,
          std::string("OpenImageIO ") + OIIO_VERSION_STRING,
          std::string("OpenColorIO ") + OCIO_NAMESPACE::GetVersion()};
}

}  // namespace weft
