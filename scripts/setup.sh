#!/usr/bin/env bash
# Installs what stamp needs on Debian 12 (bookworm). Idempotent: when every package is present it
# only checks and returns within a second or two; otherwise it runs apt-get update once, then
# installs the missing ones.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libompl-dev            # OMPL 1.5.2 (planners, state spaces, benchmark tools)
  libeigen3-dev libboost-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  libfcl-dev             # collision and distance queries
  libnlopt-cxx-dev       # keyframe optimization
  liburdfdom-dev         # robot models
  libassimp-dev          # collision meshes
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  ompl-demos python3-matplotlib   # ompl_benchmark_statistics for benchmark logs
  chromium               # headless browser test of report.html
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
