#include <gtest/gtest.h>

#include "TempDir.h"
#include "common/AtomicFile.h"
#include "common/Error.h"
#include "io/FlowIO.h"

using namespace weft;

TEST(FlowIO, RoundTripIsExact) {
  test::TempDir dir;
  Image flow = Image::make(9, 5, 2);
  for (size_t i = 0; i < flow.pixels.size(); ++i) flow.pixels[i] = 0.25f * i - 3.0f;
  writeFlow(dir / "000000.flo", flow);
  const Image read = readFlow(dir / "000000.flo");
  EXPECT_EQ(read.width, 9);
  EXPECT_EQ(read.height, 5);
  EXPECT_EQ(read.pixels, flow.pixels);
}

TEST(FlowIO, BadFilesAreNamed) {
  test::TempDir dir;
  writeTextAtomically(dir / "bad.flo", "not a flow file at all");
  for (const auto& path : {dir / "bad.flo", dir / "missing.flo"}) {
    try {
      readFlow(path);
      FAIL();
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path.filename().string()), std::string::npos);
    }
  }
}
