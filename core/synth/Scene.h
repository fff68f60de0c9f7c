#pragma once

#include <functional>
#include <string>
#include <vector>

#include "synth/Body.h"
#include "synth/Cloth.h"

namespace weft::synth {

//! One synthetic set-up: a garment sewn from its pattern, the moving body it is worn on, and the
//! timing of the simulation. Time t counts from the start of the simulation in seconds; the cloth
//! settles on the body in its rest pose until `motionStart`, the motion fades in until
//! `recordStart`, and frames are recorded from then on.
struct Scene {
  Cloth cloth;
  std::function<Body(float t)> body;
  //! Moves the pinned particles (and, while sewing, the seams' openness) for time t.
  std::function<void(Cloth& cloth, Cloth::Settings& settings, float t)> animate;
  float motionStart = 1.0f;
  float recordStart = 1.5f;
  std::string texture;  //!< the preset's usual print: stripes, checks, prints or plain
};

//! The presets: "sheet" (a cloth draped over a moving sphere), "skirt" and "dress" (flared tubes
//! on a walking body), "tshirt" (front and back panels sewn round a torso with moving arms).
//! The seed chooses where in its cycle the motion starts and scales its size by 0.85-1.15.
//! Throws weft::Error for an unknown name.
Scene makeScene(const std::string& preset, unsigned seed);

//! The preset names, for help texts.
const std::vector<std::string>& scenePresets();

}  // namespace weft::synth
