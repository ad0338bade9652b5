#!/usr/bin/env bash
# Installs everything ibatm needs on Debian bookworm (run as root, or with sudo).
# Idempotent: packages already present are left as they are.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libopenvdb-dev libboost-iostreams-dev libtbb-dev
  libopenexr-dev libpng-dev   # EXR and PNG, written and read directly (core/exr_io.h, png_io.h)
  libopenimageio-dev openimageio-tools   # other formats and montage text, loaded on demand (modules/oiio)
  python3-openvdb     # experiments/benchmarks/vdb_first_image.py writes the padded smoke volume
  libyaml-cpp-dev libeigen3-dev zlib1g-dev libxxhash-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-numpy python3-skimage python3-matplotlib python3-openimageio
  pybind11-dev python3-dev python3-pybind11 python3-pytest   # the Python module and its tests
  fonts-dejavu-core   # montage captions: OpenImageIO's render_text needs a TrueType font
  slurm-wlm munge     # the slurm tests start a one-node cluster of their own (tests/slurm/)
  ffmpeg              # turntable videos and GIF previews (experiments/claims/sequence_report.h)
  libcpp-httplib-dev nlohmann-json3-dev            # ibatm explore: its HTTP server and JSON
  chromium chromium-driver python3-selenium        # tests/browser: the explorer page in headless Chromium
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; fi
echo "setup: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
