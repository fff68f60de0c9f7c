#pragma once

#include <string>
#include <vector>

namespace weft {

//! The compute devices this build of LibTorch can use now, e.g. {"cpu", "cuda:0"}.
std::vector<std::string> availableDevices();

//! Checks a device name from the settings ("cpu", "cuda", "cuda:1", "auto") against what is
//! available and returns the one to use; throws weft::Error naming the device when it is not there.
std::string resolveDevice(const std::string& requested);

}  // namespace weft
