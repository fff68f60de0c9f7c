#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>

#include "common/EnumNames.h"
#include "prepare/PreparedClip.h"

namespace weft {

//! What represents the map: Weft's explicit UV field per frame (a multi-resolution grid trained
//! by Adam; uvfit/FieldSolver.h), the paper's MLP g(x, f) (uvfit/NetworkSolver.h), or the map's
//! pixels solved directly by local/global iterations (uvfit/LocalGlobalSolver.h).
enum class SolverKind { Field, Network, LocalGlobal };
//! The learning rate over the steps: a cosine down to 5% after the warm-up, or constant.
enum class Schedule { Cosine, Constant };
//! How the network's Jacobian is taken: finite differences of one working pixel, or autograd.
enum class JacobianMethod { FiniteDifference, Autograd };
enum class Activation { Silu, Relu };
//! The network's built-in video encoder: three 3x3 convolutions at half resolution, or the
//! shape of the paper's (a ResNet's 256 channels): ResNet-18's stem and first three stages.
enum class Encoder { Small, ResNet18 };
//! Which residuals of J^T J = [[E,F],[F,G]] L_geo sums (the paper's ablation): all three, the
//! distance terms (E and G) only, or the angle term (F) only.
enum class GeoTerms { All, Distance, Angle };

inline const EnumNames<SolverKind>& enumNames(SolverKind) {
  static const EnumNames<SolverKind> names{"solver",
                                           {{SolverKind::Field, "field"},
                                            {SolverKind::Network, "network"},
                                            {SolverKind::LocalGlobal, "local-global"}}};
  return names;
}
inline const EnumNames<Schedule>& enumNames(Schedule) {
  static const EnumNames<Schedule> names{
      "schedule", {{Schedule::Cosine, "cosine"}, {Schedule::Constant, "constant"}}};
  return names;
}
inline const EnumNames<JacobianMethod>& enumNames(JacobianMethod) {
  static const EnumNames<JacobianMethod> names{
      "jacobian",
      {{JacobianMethod::FiniteDifference, "finite-difference"},
       {JacobianMethod::Autograd, "autograd"}}};
  return names;
}
inline const EnumNames<Activation>& enumNames(Activation) {
  static const EnumNames<Activation> names{
      "activation", {{Activation::Silu, "silu"}, {Activation::Relu, "relu"}}};
  return names;
}
inline const EnumNames<Encoder>& enumNames(Encoder) {
  static const EnumNames<Encoder> names{
      "encoder", {{Encoder::Small, "small"}, {Encoder::ResNet18, "resnet18"}}};
  return names;
}
inline const EnumNames<GeoTerms>& enumNames(GeoTerms) {
  static const EnumNames<GeoTerms> names{
      "geo terms",
      {{GeoTerms::All, "all"}, {GeoTerms::Distance, "distance"}, {GeoTerms::Angle, "angle"}}};
  return names;
}

//! Everything that decides a fit: network, encoding, losses, schedule, sampling, device. One
//! plain value that travels from the GUI or the command line into the trainer and is saved with
//! the result (settings.json) and the checkpoint.
struct FitSettings {
  std::string preset = "default";  //!< the preset these values started from (for reports)
  // Preparation
  int workingSize = 256;                      //!< side of the square working grid (the paper's 256)
  double cropMargin = 0.08;                   //!< of the garment's union box, added on each side
  double minNormalZ = 0.25;                   //!< |n_z| is clamped to this when forming E, F, G
  FlowInput flowInput = FlowInput::Deshaded;  //!< what DIS tracks (prepare/PreparedClip.h)
  bool proxyAlongFlow = true;  //!< turn and shift each frame's proxy so that it follows the
                               //!< flow (the cloth), not the body, over the whole clip
  // The map (the network's settings, fourier_features down to frame_code, are its alone)
  SolverKind solver = SolverKind::Field;
  int fieldLevels = 8;          //!< field: correction grids at the working size, 1/2, 1/4, ...
  int fieldFrames = 8;          //!< field: consecutive frames each step sees (all their pixels)
  double convergeBelow = 1e-4;  //!< local-global: stop when an iteration changes the
                                //!< losses by less than this share
  double plateauBelow = 0;      //!< network, field: stop when the training loss changed by less
                                //!< than this share over the last 20% of the steps (lossFall);
                                //!< 0: run all the steps
  double tmpRobustPx = 6.0;     //!< field, local-global: a flow link that misses the map by
                                //!< more than this (working px) lets go (a truncated quadratic):
                                //!< a hand's flow cannot drag the cloth. The local-global preset:
                                //!< 2; the network (and paper) keep plain least squares
  double foldHiddenPx = 0;      //!< local-global: working px of cloth that a fold line hides
                                //!< per radian the normal turns across it, where the map may
                                //!< jump (docs/method.md, "Folds that hide cloth"); 0: the map
                                //!< stays continuous there
  int windowFrames = 0;         //!< local-global: frames solved together, window after window,
                                //!< each beginning at a frame of the one before, held (its
                                //!< memory grows with a window, not the clip); 0: the whole clip
                                //!< where its system fits in 4 GiB (or half of the memory, if
                                //!< less), else as many frames at a time as do
  // Network g(x, f)
  int fourierFeatures = 64;   //!< frequencies; the encoding has 2x as many values
  double fourierSigma = 1.0;  //!< std of the frequencies, cycles per half crop
  int layers = 6;
  int width = 128;
  Activation activation = Activation::Silu;
  bool proxyResidual = true;         //!< g = proxy + MLP(Fourier(proxy(x)), f) instead of the
                                     //!< paper's MLP(Fourier(x), f): see UvNetwork.h
  int featureChannels = 8;           //!< per-pixel video features from the small encoder (0: none)
  Encoder encoder = Encoder::Small;  //!< resnet18: 256 feature channels at 1/16 of the working
                                     //!< grid, trained with the map (docs/method.md)
  std::string backbone;              //!< a TorchScript file: (1, 6, H, W) -> (1, C, h, w) features
                                     //!< used instead of the built-in encoder (empty: built-in)
  int frameCode = 0;                 //!< size of a learned per-frame code (0: none; docs/method.md)
  // Losses (means over pixels; L_prox and L_tmp in units of half the working grid)
  double weightGeo = 1.0;
  GeoTerms geoTerms = GeoTerms::All;
  bool geoRelative = true;  //!< weigh each pixel's L_geo residual by 1/((E+G)/2)^2, so
                            //!< that steep pixels count by their relative stretch error
  double weightProx = 0.2;
  double weightZ = 1.0;       //!< 0.01 (the paper's) let maps fold here: see docs/method.md
  double weightTmp = 1000.0;  //!< in the normalised units, 1 px^2 is 1/(half grid)^2; the
                              //!< network preset: 100, the paper's: 0.3; it also sets
                              //!< proxy_along_flow's balance
  int proxWarmup = 0;         //!< first steps on L_prox alone, so that a network that does
                              //!< not start at the proxy (the paper's form) starts near it
  JacobianMethod jacobian = JacobianMethod::FiniteDifference;  //!< measured: docs/method.md
  // Optimisation
  int iterations = 0;          //!< steps; 0: automatic (stepsFor: the field solver's need
                               //!< grows with the clip, since each step sees a window of it)
  int batch = 2048;            //!< pixels per step
  double learningRate = 3e-3;  //!< the network's presets: 1e-3 (Weft's), 1e-4 (the paper's)
  Schedule schedule = Schedule::Cosine;
  int checkpointEvery = 250;  //!< steps between checkpoints (a long clip's: more, see Trainer::run)
  unsigned seed = 1;
  std::string device = "cpu";  //!< cpu, cuda, cuda:N or auto
  int threads = 1;  //!< threads of math; 0: one per core. LibTorch and OpenBLAS ran fastest
                    //!< on one of two cores for the network, and as fast for the field; the
                    //!< local/global solver's frames run in parallel (docs/method.md)

  bool operator==(const FitSettings& o) const;

  //! The part of these settings that preparation reads.
  PrepareSettings preparation() const;

  //! The steps a fit of `frames` frames runs: `iterations`, or when that is 0, for the field
  //! solver 25 per frame and at least 300 (each frame then sees about 200 updates of its window),
  //! for the network 1500, for the local/global solver at most 200 iterations (it stops
  //! earlier when it has converged).
  int stepsFor(int frames) const;

  //! `threads`, with 0 resolved to this machine's cores.
  int threadCount() const;

  //! Throws weft::Error naming the first field with a value the trainer cannot use.
  void validate() const;

  //! The named presets: "default" (Weft's field solver, chosen on measurements), "preview" (the
  //! same, fewer steps, for a first look), "network" (Weft's network, the default before the field
  //! solver) and "paper" (the paper's network and weights). Throws weft::Error for other names.
  static FitSettings named(const std::string& preset);
};

void to_json(nlohmann::json& j, const FitSettings& s);
void from_json(const nlohmann::json& j, FitSettings& s);

}  // namespace weft
