#!/usr/bin/env bash
# Installs the Debian packages the build and the tests need, only those that are missing.
# Everything comes from Debian's archive through apt-get; nothing else is downloaded.
set -euo pipefail

packages=(
  cmake g++ gcc make pkg-config  # gcc: the exported C controller is compiled by the tests
  libeigen3-dev libboost-dev
  nlohmann-json3-dev libcpp-httplib-dev libcli11-dev libssl-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libpng-dev zlib1g-dev
  libfreetype-dev fonts-dejavu-core  # the snapshots' text: FreeType and DejaVu Sans
  libosmesa6-dev libegl-dev libegl1-mesa-dev libgl-dev
  libegl-mesa0 libgl1-mesa-dri
  clang libclang-rt-14-dev
  curl python3 python3-jsonschema
)

missing=()
for package in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "install-deps: every package is present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
