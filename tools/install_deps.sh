#!/usr/bin/env bash
# Installs the Debian packages vibrobed needs that are missing. Idempotent:
# nothing is downloaded when everything is there. Needs root (or sudo).
# (chromium: the browser check of the HTML report; python3-venv: the test of
# the installed Python package. tools/install_python.sh installs that package.)
set -euo pipefail

packages=(
  g++ cmake ninja-build git pkg-config
  libgtest-dev libgmock-dev libbenchmark-dev
  libtomlplusplus-dev libcli11-dev libfmt-dev libeigen3-dev
  openmpi-bin libopenmpi-dev libboost-mpi-dev libboost-serialization-dev
  libhdf5-openmpi-dev hdf5-tools
  libspdlog-dev nlohmann-json3-dev
  python3 python3-h5py python3-numpy python3-matplotlib python3-pytest
  python3-pandas python3-xarray python3-setuptools python3-pip python3-venv
  clang clang-tidy help2man chromium   # clang: tools/fuzz.sh (libFuzzer)
)
if [[ "${1:-}" == "--with-slurm" ]]; then
  packages+=(slurmctld slurmd slurm-client munge iproute2)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  exit 0
fi
echo "install_deps: installing ${missing[*]}" >&2
sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
# Daemons must not be started by package scripts (tests start their own).
policy=/usr/sbin/policy-rc.d
created_policy=0
if [[ ! -e $policy && -z $sudo ]]; then
  printf '#!/bin/sh\nexit 101\n' > "$policy" && chmod +x "$policy" && created_policy=1
fi
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
if ((created_policy)); then rm -f "$policy"; fi
