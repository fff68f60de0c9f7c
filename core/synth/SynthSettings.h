#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>

namespace weft {

//! What `weft-cli synth` makes: a simulated garment clip with its ground truth.
struct SynthSettings {
  std::string preset = "dress";  //!< sheet, skirt, dress or tshirt
  int frames = 16;
  int size = 256;     //!< width and height of the frames in pixels
  unsigned seed = 1;  //!< varies the print's colours and angle, and the motion's phase and size
  double fps = 24.0;
  std::string texture = "auto";      //!< stripes, checks, prints, plain, or auto (the preset's own)
  int substeps = 16;                 //!< simulation steps per frame
  int iterations = 10;               //!< constraint iterations per step
  std::string occluder = "none";     //!< none, arm or hand: a body part in front of the garment
  double occluderShare = 0.4;        //!< of the frames, the middle ones, that it is in view
  std::string background = "plain";  //!< plain (a dark gradient) or cluttered (a patterned wall
                                     //!< close to the garment's colour, with posters)
  std::string light = "white";       //!< white, coloured (pink) or mixed (a warm key, a cool fill)
  double grain = 0;  //!< the camera's grain: noise of this spread in the frames' values (0-1)
  //! Motion blur: the shutter is open this many degrees of the frame interval, centred on the
  //! frame's time (0: an instant).
  double shutterAngle = 0;

  bool operator==(const SynthSettings& o) const {
    return preset == o.preset && frames == o.frames && size == o.size && seed == o.seed &&
           fps == o.fps && texture == o.texture && substeps == o.substeps &&
           iterations == o.iterations && occluder == o.occluder &&
           occluderShare == o.occluderShare && background == o.background && light == o.light &&
           grain == o.grain && shutterAngle == o.shutterAngle;
  }
};

void to_json(nlohmann::json& j, const SynthSettings& s);
void from_json(const nlohmann::json& j, SynthSettings& s);

//! What the generator measured on the clip it made (gt/synth.json), held to by the tests.
struct SynthReport {
  double meanStrain = 0;        //!< mean |sigma - 1| of the cloth's triangles over the frames
  double tiltedFraction = 0;    //!< garment pixels whose normal is > 25 degrees from the view
  double meanFlow = 0;          //!< mean forward-flow length over garment pixels, px per frame
  double occludedFraction = 0;  //!< garment pixels whose point is hidden in the next frame
  double garmentFraction = 0;   //!< share of the frame covered by the garment
  double cmPerPixel = 0;
  int occluderFrames = 0;    //!< frames in which the occluder hides some of the garment
  double occluderCover = 0;  //!< share of the garment's pixels it hides, in those frames
};

void to_json(nlohmann::json& j, const SynthReport& r);
void from_json(const nlohmann::json& j, SynthReport& r);

}  // namespace weft
