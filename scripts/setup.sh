#!/usr/bin/env bash
# Installs what Sinew needs on Debian 12 (run as root, or with sudo available).
set -euo pipefail
packages=(build-essential cmake pkg-config libsimbody-dev libsundials-dev libeigen3-dev
          liburdfdom-dev libtinyxml2-dev libgtest-dev python3 python3-matplotlib python3-numpy
          python3-scipy clang libclang-rt-14-dev  # clang + its runtimes: libFuzzer
          python3-pip python3-setuptools python3-wheel python3-venv  # pip install ./python, offline
          octave octave-dev scilab-cli scilab-full-bin  # hosts: MEX (mkoctfile), Xcos block
          libxml2-utils  # xmllint: the FMU description against the FMI schema
          locales  # localedef: the decimal-comma locale test
          zlib1g-dev libjs-three chromium  # sinew view: compressed meshes, three.js, its test
          nlohmann-json3-dev openmpi-bin libopenmpi-dev  # sinew sweep: its spec, Open MPI
          pmccabe)  # scripts/function_lengths.sh
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
