#!/usr/bin/env bash
# Installs every Debian 12 package cfgen needs to build, test and run. Idempotent; run as root.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
APT_OPTS=(-o DPkg::Lock::Timeout=600 -y --no-install-recommends)
PKGS=(
  build-essential cmake git ca-certificates python3
  libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev libboost-dev
  libfcl-dev libccd-dev
  nlohmann-json3-dev libcli11-dev libpugixml-dev zlib1g-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libopencv-dev
  libmimalloc-dev
)
# SUMO (cfgen synth and its tests) and a single-node Slurm with munge (the Slurm array test of cfgen
# export). CF_WITH_SYNTH=0 / CF_WITH_EXPORT=0 in the environment leave them out (then configure with
# -DCF_WITH_SYNTH=OFF / -DCF_WITH_EXPORT=OFF).
[ "${CF_WITH_SYNTH:-1}" = 1 ] && PKGS+=(sumo sumo-tools)
# The Python package (python/, docs/python.md): pybind11, numpy, PyTorch (cfgen.torch), Pillow (decoded frames)
# and pytest for its tests, all for the system /usr/bin/python3. CF_WITH_PYTHON=0 leaves them out
# (-DCF_WITH_PYTHON=OFF).
[ "${CF_WITH_PYTHON:-1}" = 1 ] && PKGS+=(python3-dev pybind11-dev python3-numpy python3-torch python3-pytest python3-pil)
[ "${CF_WITH_EXPORT:-1}" = 1 ] && PKGS+=(slurmctld slurmd slurm-client munge)
# clang + libFuzzer for the harnesses in fuzz/ (scripts/fuzz.sh, run by scripts/test.sh; docs/reliability.md).
# CF_WITH_FUZZ=0 leaves them out.
[ "${CF_WITH_FUZZ:-1}" = 1 ] && PKGS+=(clang libclang-rt-14-dev)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}"
  apt-get -o DPkg::Lock::Timeout=600 update
  apt-get install "${APT_OPTS[@]}" "${missing[@]}"
else
  echo "install-deps: all ${#PKGS[@]} packages present"
fi
