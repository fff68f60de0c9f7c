#include "common/ComputeDevice.h"

#include <torch/torch.h>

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

}  // namespace weft
