#!/bin/sh
# scripts/check-deps.sh [--packages] WHAT — are the build/test/run
# dependencies installed?  WHAT: build (compiler libraries), run (+ gnuplot
# for the figures), test (+ Debian's python3 with numpy, pytest, setuptools,
# venv for the Python package's tests), all.  Checks with pkg-config and
# command -v only; never installs.  Prints what is missing and exits 1;
# with --packages prints only the Debian package names (for install-deps).
pkgs_only=0
[ "$1" = "--packages" ] && { pkgs_only=1; shift; }
what=${1:-all}
missing=""
add() { missing="$missing $1"; }

command -v cc >/dev/null 2>&1 || command -v gcc >/dev/null 2>&1 || add gcc
command -v make >/dev/null 2>&1 || add make
if command -v pkg-config >/dev/null 2>&1; then
    for pc in fftw3:libfftw3-dev lapacke:liblapacke-dev openblas:libopenblas-dev \
              gsl:libgsl-dev inih:libinih-dev; do
        pkg-config --exists "${pc%%:*}" 2>/dev/null || add "${pc#*:}"
    done
else
    add "pkg-config libfftw3-dev liblapacke-dev libopenblas-dev libgsl-dev libinih-dev"
fi
case $what in run|test|all)
    command -v gnuplot >/dev/null 2>&1 || add gnuplot-nox ;;
esac
case $what in test|all)
    command -v c++ >/dev/null 2>&1 || add g++ # the C++ header check
    # Debian's python3 (not a pyenv/conda one): the package must work with
    # the distribution's numpy, setuptools and pytest, offline.
    py=/usr/bin/python3
    if [ ! -x $py ]; then
        add "python3 python3-numpy python3-pytest python3-setuptools python3-venv"
    else
        $py -c 'import numpy' 2>/dev/null || add python3-numpy
        $py -c 'import pytest' 2>/dev/null || add python3-pytest
        $py -c 'import setuptools' 2>/dev/null || add python3-setuptools
        $py -c 'import wheel' 2>/dev/null || add python3-wheel
        $py -c 'import ensurepip, venv' 2>/dev/null || add python3-venv
    fi
    # Open MPI: build/slabtrack-mpi and the study's mpirun tests
    command -v mpicc >/dev/null 2>&1 || add "openmpi-bin libopenmpi-dev"
    # clang (libFuzzer: the fuzz smoke run of make test; make test-tsan) and
    # its OpenMP runtime
    command -v clang >/dev/null 2>&1 || add clang
    ls /usr/lib/llvm-*/lib/libomp.so >/dev/null 2>&1 || add libomp-dev ;;
esac
missing=$(echo $missing)
[ -z "$missing" ] && exit 0
if [ $pkgs_only = 1 ]; then
    echo "$missing"
else
    echo "slabtrack: missing Debian packages for 'make $what': $missing" >&2
    echo "slabtrack: run 'make deps' (as root or with sudo) to install them" >&2
fi
exit 1
