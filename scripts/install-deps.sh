#!/usr/bin/env bash
# Installs blendsim's build and test dependencies from Debian's archive. Idempotent: packages
# already present are skipped, so .ci/run, the README and a fresh machine can all call it.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git clang-format
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler libabsl-dev
  libeigen3-dev libhdf5-dev hdf5-tools libsqlite3-dev sqlite3
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev libboost-math-dev libyaml-cpp-dev
  libplplot-dev plplot-driver-cairo
  python3 python3-h5py python3-numpy python3-yaml python3-jsonschema  # spec_schema test
  chromium libpng-dev  # libs/report's browser test: headless Chromium, PNG encode/decode
)
# Optional extras: liggghts for bench/ (the reference DEM code), paraview (pvpython, ~440 MB)
# for the tests xdmf.paraview_reads_posed_vessel and examples.xdmf_opens_in_paraview (skipped
# without it; Debian 12's python3-vtk9 has no XDMF reader), clang with libFuzzer and libomp for
# bench/fuzz_spec.sh (the slow test fuzz.spec_reader).
for arg in "$@"; do
  case $arg in
    --bench) PACKAGES+=(liggghts) ;;
    --paraview) PACKAGES+=(paraview python3-paraview) ;;
    --fuzz) PACKAGES+=(clang libclang-rt-14-dev libomp-dev) ;;
    *) echo "install-deps: unknown option $arg (known: --bench --paraview --fuzz)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
