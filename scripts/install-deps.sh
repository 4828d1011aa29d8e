#!/bin/sh
# Install the Debian packages slabtrack needs, only when pkg-config (or the
# command itself) does not find them.  Run as root (CI is) or with sudo.
set -e
need=""
for pc in fftw3:libfftw3-dev lapacke:liblapacke-dev openblas:libopenblas-dev \
          gsl:libgsl-dev inih:libinih-dev; do
    mod=${pc%%:*}; pkg=${pc#*:}
    pkg-config --exists "$mod" 2>/dev/null || need="$need $pkg"
done
command -v pkg-config >/dev/null 2>&1 || need="$need pkg-config"
command -v gnuplot >/dev/null 2>&1 || need="$need gnuplot-nox"
# Open MPI: build/slabtrack-mpi (study across ranks); optional for the rest
command -v mpicc >/dev/null 2>&1 || need="$need openmpi-bin libopenmpi-dev"
# clang (libFuzzer, `make fuzz`) and its OpenMP runtime
command -v clang >/dev/null 2>&1 || need="$need clang"
ls /usr/lib/llvm-*/lib/libomp.so >/dev/null 2>&1 || need="$need libomp-dev"
[ -z "$need" ] && exit 0
echo "install-deps: installing$need" >&2
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends $need
