#include "common/Device.h"

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/imageio.h>
#include <torch/torch.h>

#include <opencv2/core/version.hpp>

#include "common/Error.h"

namespace weft {

std::vector<std::string> availableDevices() {
  std::vector<std::string> devices{"cpu"};
  if (torch::cuda::is_available()) {
    for (size_t i = 0; i < torch::cuda::device_count(); ++i)
      devices.push_back("cuda:" + std::to_string(i));
  }
  return devices;
}

std::string resolveDevice(const std::string& requested) {
  const auto devices = availableDevices();
  if (requested.empty() || requested == "auto") return devices.back() == "cpu" ? "cpu" : "cuda:0";
  const std::string name = requested == "cuda" ? "cuda:0" : requested;
  for (const auto& d : devices)
    if (d == name) return d;
  std::string list;
  for (const auto& d : devices) list += (list.empty() ? "" : ", ") + d;
  throw Error("device '" + requested + "' is not available in this build (available: " + list +
              ")");
}

std::vector<std::string> libraryVersions() {
  return {"LibTorch " TORCH_VERSION, std::string("OpenCV ") + CV_VERSION,
          std::string("OpenImageIO ") + OIIO_VERSION_STRING,
          std::string("OpenColorIO ") + OCIO_NAMESPACE::GetVersion()};
}

}  // namespace weft
