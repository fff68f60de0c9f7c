#!/usr/bin/env bash
# Installs the Debian 12 packages Weft needs to build, test and run; does nothing when all are there.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  clang-format-14                            # the tests check that every C++ file is formatted
  clang-14 libclang-rt-14-dev llvm-14        # the sanitizer job: libFuzzer, ASan, UBSan, symbolizer
  libtorch-dev libopenblas0-pthread          # LibTorch; OpenBLAS makes its matrix products ~20x faster
  libopencv-dev ffmpeg                       # OpenCV with its FFmpeg video backend
  libopenimageio-dev openimageio-tools       # OIIO's CMake config needs the tools package
  libopencolorio-dev
  libopenexr-dev libdeflate-dev              # OpenEXR's core library; libdeflate inflates ZIP EXRs
  nlohmann-json3-dev
  libeigen3-dev                              # sparse Cholesky of the local/global solver
  libssl-dev                                 # SHA-256 of model files
  python3-onnx                               # the tests write stand-in ONNX models with it
  qt6-base-dev libqt6opengl6-dev qt6-charts-dev libgl-dev libegl-dev
  libgtest-dev libgmock-dev
  xvfb xauth libgl1-mesa-dri imagemagick     # GUI checks and screenshots under a virtual display
  appstream                                  # validates the AppStream metainfo the install carries
  munge slurmctld slurmd slurm-client        # the farm test starts a one-node Slurm
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages are installed"
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
echo "install-deps: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
