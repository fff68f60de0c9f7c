#include <gtest/gtest.h>

#include <algorithm>

#include "ExpectError.h"
#include "common/ComputeDevice.h"
#include "common/Error.h"

using namespace weft;

TEST(Device, TheCpuIsAlwaysThereAndAutoPicksAnAvailableDevice) {
  const auto devices = availableDevices();
  ASSERT_FALSE(devices.empty());
  EXPECT_EQ(devices.front(), "cpu");
  EXPECT_EQ(resolveDevice("cpu"), "cpu");
  const std::string chosen = resolveDevice("auto");
  EXPECT_NE(std::find(devices.begin(), devices.end(), chosen), devices.end());
}

TEST(Device, AnUnavailableDeviceIsNamed) {
  test::expectError([] { resolveDevice("cuda:99"); }, "'cuda:99' is not available");
  EXPECT_THROW(resolveDevice("tpu"), Error);
}
