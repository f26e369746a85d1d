#!/usr/bin/env bash
# Installs Noctua's build and test dependencies: Debian packages only, the exact list.
# Idempotent: does nothing when every package is already installed.
set -euo pipefail

PACKAGES=(
  g++ cmake ninja-build pkg-config git
  lld                      # fast linker (CMake falls back to GNU ld without it)
  libopencv-dev            # OpenCV 4.6: matchers, calibration, drawing
  libopencv-contrib-dev    # OpenCV contrib: aruco (ChArUco calibration targets)
  libopenimageio-dev       # image files: PNG/TIFF/PNM/JPEG/EXR/PFM
  libcli11-dev             # command lines
  nlohmann-json3-dev       # configs, sidecars, manifests, reports
  libtbb-dev               # threads
  libeigen3-dev            # linear algebra
  libssl-dev               # sha256 of inputs (libcrypto)
  zlib1g-dev               # PNG structure checks (crc32)
  libgtest-dev             # unit and CLI tests
  libbenchmark-dev         # benchmarks
  libmaxflow-dev           # Boykov-Kolmogorov max-flow (noctua-detect segmentation)
  liboctomap-dev           # occupancy reference (grid benchmark and agreement test; optional in CMake)
  libaravis-dev            # noctua-capture: GigE Vision / USB3 Vision cameras
  libusb-1.0-0-dev         # named by aravis-0.8.pc but not a dependency of libaravis-dev
  libv4l-dev               # noctua-capture: V4L2 cameras (libv4l2)
  libjpeg-dev              # noctua-capture: V4L2 motion JPEG frames
  aravis-tools             # arv-fake-gv-camera-0.8: the capture tests' GigE Vision cameras
  iproute2                 # ip: the capture tests give each fake camera its own loopback address
  chromium                 # headless browser: tests/cli/report_cli_test.cpp loads the HTML report, screenshots it
  # issue 10 fan-out (scripts/fanout, scripts/slurm; tests/cli/fanout_test.sh):
  parallel                 # GNU parallel: scripts/fanout/parallel.sh
  slurm-wlm                # slurmctld + slurmd + sbatch: the test's single-node cluster on loopback
  munge                    # Slurm's authentication daemon (munged, mungekey)
  jq                       # JSON in scripts/pipeline.sh and the fan-out scripts (presets, run.json)
  # issue 20 fuzzing (scripts/fuzz.sh, tests/fuzz): libFuzzer comes with clang
  clang-14                 # clang++-14: the fuzz build
  libclang-rt-14-dev       # libFuzzer and the ASan/UBSan runtimes for clang
  llvm-14                  # llvm-symbolizer-14: symbolised sanitizer reports
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
  SUDO="sudo"
fi
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -q
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
