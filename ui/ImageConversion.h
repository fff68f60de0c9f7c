#pragma once

#include <QImage>

#include "io/Image.h"

namespace weft::ui {

//! A display-encoded core image (RGB or RGBA in [0, 1]) as an 8-bit QImage for painting.
QImage toQImage(const Image& display);

}  // namespace weft::ui
