#!/usr/bin/env bash
# slurm/build_cluster.sh — build vibrobed on a cluster (login node or a build job).
#
#   slurm/build_cluster.sh [BUILD_DIR] [extra cmake arguments...]
#
# BUILD_DIR defaults to build/ in the source tree, which is where slurm/campaign.sbatch
# looks for the binary (build/src/app/vibrobed relative to the submit directory).
# Load the toolchain first; examples (names differ between sites, check `module avail`,
# `module spider hdf5` or `spack find`):
#
#   # Lmod / Environment Modules
#   # module load gcc/12 openmpi/4.1 hdf5/1.10-parallel boost/1.83 cmake/3.27
#   # module load fmt cli11 tomlplusplus googletest google-benchmark   # if the site has them
#
#   # Spack (hdf5 must be the MPI build, Boost must have mpi and serialization)
#   # spack install hdf5+mpi boost+mpi+serialization fmt cli11 tomlplusplus cmake ninja   (googletest benchmark only with WITH_TESTS=1)
#   # spack load hdf5+mpi boost+mpi fmt cli11 tomlplusplus googletest benchmark cmake ninja
#
# Requirements: a C++20 compiler (GCC >= 11 or Clang >= 14) behind mpicxx, MPI, Boost >= 1.74
# (mpi, serialization; built against the same MPI), parallel HDF5 >= 1.10, CMake >= 3.25, fmt,
# CLI11, toml++, GoogleTest and Google Benchmark (the top-level CMakeLists needs the last two
# even though only the vibrobed target is built here).  Libraries outside the default paths:
# CMAKE_PREFIX_PATH=/path/one:/path/two slurm/build_cluster.sh, or -DHDF5_ROOT=... etc.
#
# Environment knobs:
#   JOBS=N        parallel build jobs (default: nproc, at most 8; login nodes are shared)
#   NATIVE=1      -march=native (only if the compute nodes have the login node's CPU)
#   BUILD_TYPE=X  CMake build type (default Release)
set -euo pipefail

SRC=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD=${1:-$SRC/build}
(($# > 0)) && shift
PROG=slurm/build_cluster.sh

log() { echo "$PROG: $*"; }
warn() { echo "$PROG: warning: $*" >&2; }
die() { echo "$PROG: error: $*" >&2; exit 1; }

# ------------------------------------------------------------- compilers ---
MPICXX=${MPICXX:-$(command -v mpicxx || command -v mpic++ || command -v mpiCC || true)}
[[ -n $MPICXX ]] || die "mpicxx not found: load an MPI module (e.g. 'module load openmpi') or 'spack load openmpi'"
MPICC=${MPICC:-$(command -v mpicc || true)}
[[ -n $MPICC ]] || die "mpicc not found next to $MPICXX"
log "MPI C++ wrapper: $MPICXX"
"$MPICXX" --version 2>/dev/null | head -n1 | sed "s|^|$PROG:   compiler: |" || true
command -v mpirun >/dev/null 2>&1 && log "mpirun: $(command -v mpirun) ($(mpirun --version 2>&1 | head -n1))"

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat >"$tmp/cxx20.cpp" <<'EOF'
#include <concepts>
#include <mpi.h>
#include <span>
template <std::integral T> T twice(T x) { return 2 * x; }
int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int v[2] = {1, 2};
  std::span<int> s(v);
  MPI_Finalize();
  return twice(static_cast<int>(s.size())) == 4 ? 0 : 1;
}
EOF
if ! "$MPICXX" -std=c++20 -o "$tmp/cxx20" "$tmp/cxx20.cpp" >"$tmp/cxx20.log" 2>&1; then
    sed 's/^/  | /' "$tmp/cxx20.log" | tail -n 15 >&2
    die "$MPICXX cannot compile C++20 with MPI: load a newer compiler (GCC >= 11) and the MPI built with it"
fi
log "C++20 + MPI test program compiles"

# ---------------------------------------------------------- parallel HDF5 ---
hdf5_parallel=unknown
if command -v h5pcc >/dev/null 2>&1; then
    hdf5_parallel=yes
    log "parallel HDF5 wrapper: $(command -v h5pcc)"
    h5pcc -showconfig 2>/dev/null | grep -E '^[[:space:]]*HDF5 Version:' | sed "s|^[[:space:]]*|$PROG:   |" || true
elif command -v h5cc >/dev/null 2>&1; then
    if h5cc -showconfig 2>/dev/null | grep -Eiq 'Parallel HDF5:[[:space:]]*yes'; then
        hdf5_parallel=yes
    else
        hdf5_parallel=no
    fi
fi
if [[ $hdf5_parallel == unknown ]]; then
    for inc in ${HDF5_ROOT:+$HDF5_ROOT/include} ${HDF5_DIR:+$HDF5_DIR/include} ${CPATH//:/ } /usr/include/hdf5/openmpi; do
        if [[ -f $inc/H5pubconf.h ]]; then
            if grep -Eq '#define H5_HAVE_PARALLEL 1' "$inc/H5pubconf.h"; then hdf5_parallel=yes; else hdf5_parallel=no; fi
            log "HDF5 headers: $inc"
            break
        fi
    done
fi
case $hdf5_parallel in
    yes) log "HDF5 is the parallel (MPI) build" ;;
    no) die "the HDF5 found is serial: load the MPI build (e.g. 'module load hdf5/1.10-parallel', 'spack load hdf5+mpi')" ;;
    *) warn "no h5pcc/h5cc and no H5pubconf.h found: CMake will look for parallel HDF5 itself (set HDF5_ROOT if it fails)" ;;
esac

# ------------------------------------------------------------------ cmake ---
command -v cmake >/dev/null 2>&1 || die "cmake not found (module load cmake, or spack load cmake)"
cmake_version=$(cmake --version | head -n1 | grep -Eo '[0-9]+\.[0-9]+' | head -n1)
if [[ $(printf '%s\n3.25\n' "$cmake_version" | sort -V | head -n1) != 3.25 ]]; then
    die "CMake $cmake_version is too old: 3.25 or newer is needed"
fi
generator=()
if [[ ! -f $BUILD/CMakeCache.txt ]]; then
    if command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); else generator=(-G "Unix Makefiles"); fi
fi
JOBS=${JOBS:-$(n=$(nproc 2>/dev/null || echo 4); ((n > 8)) && n=8; echo "$n")}

config=(-S "$SRC" -B "$BUILD" "${generator[@]}"
    -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}"
    -DMPI_C_COMPILER="$MPICC" -DMPI_CXX_COMPILER="$MPICXX"
    -DHDF5_PREFER_PARALLEL=ON
    -DVIBROBED_BUILD_TESTS="$([[ ${WITH_TESTS:-0} == 1 ]] && echo ON || echo OFF)"
    -DVIBROBED_NATIVE="$([[ ${NATIVE:-0} == 1 ]] && echo ON || echo OFF)")
log "configuring: cmake ${config[*]} $*"
cmake "${config[@]}" "$@"
log "building vibrobed with $JOBS job(s)"
cmake --build "$BUILD" -j"$JOBS" --target vibrobed

BIN=$BUILD/src/app/vibrobed
[[ -x $BIN ]] || die "build finished but $BIN is missing"
"$BIN" --help >/dev/null || die "$BIN --help failed"
if command -v ldd >/dev/null 2>&1; then
    ldd "$BIN" | grep -Ei 'libmpi|hdf5|boost_mpi' | sed "s|^[[:space:]]*|$PROG:   linked: |" || true
fi
log "built $BIN"
if [[ $BUILD != "$SRC/build" ]]; then
    log "campaign.sbatch looks for build/src/app/vibrobed: submit with VIBROBED_BIN=$BIN sbatch ..."
fi
log "next: sbatch slurm/campaign.sbatch campaigns/quick.toml quick.h5   (see slurm/README.md)"
