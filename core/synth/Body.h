#pragma once

#include <vector>

#include "synth/Vec3.h"

namespace weft::synth {

//! One rigid piece of the synthetic body: the points within `radius` of the segment a-b.
//! A sphere is a capsule with a == b.
struct Capsule {
  Vec3 a, b;
  float radius = 1;
  int frontPart = 2;  //!< DensePose part index (legacy 1-24) of the side facing the camera
  int backPart = 1;   //!< ... and of the side facing away
  bool splitLeftRight =
      false;            //!< the head: part by the side of the body instead (23 right, 24 left)
  Vec3 chartA, chartB;  //!< axis of the DensePose chart (the capsule's own, or its body part's)
};

//! The body at one moment: the capsules the cloth collides with and DensePose is rendered from.
using Body = std::vector<Capsule>;

//! Closest point to p on the segment a-b.
Vec3 closestOnSegment(const Vec3& p, const Vec3& a, const Vec3& b);

//! Moves p out of every capsule (plus `margin`); returns true when it had to.
bool pushOutOfBody(const Body& body, float margin, Vec3& p);

}  // namespace weft::synth
