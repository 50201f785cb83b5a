#!/usr/bin/env bash
# Installs sunlapse's Debian packages (idempotent: apt-get runs only when
# something is missing). Run as root on Debian 12.
set -euo pipefail

packages=(
  # build
  build-essential cmake pkg-config git
  # libraries the design names
  libopenexr-dev libeigen3-dev libglm-dev libglfw3-dev libtinygltf-dev
  nlohmann-json3-dev libcli11-dev libpng-dev libepoxy-dev libegl-dev
  libimgui-dev libgtest-dev libgmock-dev libbenchmark-dev
  # the PCA's Gram matrix on OpenBLAS's SSYRK, through Eigen's BLAS backend
  libopenblas-dev
  # OpenGL: Mesa's EGL and llvmpipe for headless rendering
  libegl-mesa0 libgl1-mesa-dri libglx-mesa0
  # renderers
  blender povray
  # tests and benchmarks: Xvfb for the viewer, PyEphem as the sun reference,
  # numpy on OpenBLAS as the PCA peer, ffmpeg for time-lapse movies
  xvfb xauth python3 python3-ephem python3-numpy libopenblas0-pthread ffmpeg
  # farm bakes: a real single-node Slurm (slurmctld + slurmd) for the tests
  slurm-wlm munge
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "sunlapse: installing ${#missing[@]} Debian packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
