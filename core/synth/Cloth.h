#pragma once

#include <array>
#include <vector>

#include "synth/Body.h"
#include "synth/Vec3.h"

namespace weft::synth {

//! A garment as a position-based-dynamics cloth (Mueller et al. 2007): particles on its sewing
//! pattern, near-inextensible stretch constraints on the pattern's triangle edges, weak bending
//! constraints across edges, seams that pull sewn edges together, pins, and collision with a body.
//! Hanging cloth also gets long-range attachments (Kim et al. 2012): no particle may be farther
//! from its nearest pin than along the pattern, which stops the sag that plain Gauss-Seidel
//! iterations leave in long garments.
//! Rest lengths come from the flat pattern, so the pattern coordinates are the true (isometric)
//! texture map of the simulated surface.
class Cloth {
 public:
  //! Appends a particle at `position` whose pattern coordinates are (u, v) cm on `panel`.
  int addParticle(const Vec3& position, float u, float v, int panel);
  //! Appends a triangle of three particles of one panel.
  void addTriangle(int a, int b, int c);
  //! Sews particle a to particle b: their distance is held at Settings::seamOpen times the
  //! distance they start at, so a scene closes its seams by lowering seamOpen to 0.
  void addSeam(int a, int b);
  //! Holds a particle where setPinTarget puts it.
  void pin(int particle);
  void setPinTarget(int particle, const Vec3& position);
  //! Builds the stretch and bending constraints; call once after the mesh is complete.
  void finish();

  struct Settings {
    float gravity = 981.0f;        //!< cm/s^2
    float damping = 0.6f;          //!< per second, of the velocity
    float bendStiffness = 0.3f;    //!< per iteration, of the bending constraints
    float seamOpen = 0.0f;         //!< share of the sewn edges' starting gap still left open
    float friction = 0.3f;         //!< share of the velocity lost at a body contact
    float collisionMargin = 0.4f;  //!< cm between cloth and body
    int iterations = 4;
  };
  //! Advances by dt seconds against the body.
  void step(float dt, const Body& body, const Settings& settings);

  //! Mean over triangles (area-weighted) of |sigma - 1| for both singular values of the
  //! deformation from pattern to 3D: 0 for a perfect isometry.
  double meanStrain() const;
  //! Flips triangles so that their normals point away from `inside` where most of a panel does.
  void orientOutwards(const Vec3& inside, bool awayFromAxisY);

  const std::vector<Vec3>& positions() const { return position_; }
  const std::vector<std::array<float, 2>>& pattern() const { return pattern_; }
  const std::vector<int>& panels() const { return panel_; }
  const std::vector<std::array<int, 3>>& triangles() const { return triangles_; }

 private:
  struct Distance {
    int i, j;
    float rest;
  };
  void project(const Distance& c, float stiffness);

  std::vector<Vec3> position_;
  std::vector<Vec3> velocity_;
  std::vector<float> inverseMass_;
  std::vector<std::array<float, 2>> pattern_;
  std::vector<int> panel_;
  std::vector<std::array<int, 3>> triangles_;
  std::vector<Distance> stretch_;
  std::vector<Distance> bend_;
  std::vector<Distance> seams_;  // rest = starting gap
  std::vector<Distance>
      tethers_;  // particle i no farther than rest from pin j (long-range attachments)
  std::vector<Vec3> pinTarget_;
  std::vector<int> pins_;
};

//! Area-weighted vertex normals of a shape of the mesh (outward, after Cloth::orientOutwards).
std::vector<Vec3> vertexNormals(const std::vector<Vec3>& positions,
                                const std::vector<std::array<int, 3>>& triangles);

}  // namespace weft::synth
