#!/bin/sh
# tests/lib/test_python.sh BUILD — the Python package as a user installs it:
# a venv on Debian's python3 with its system packages (numpy), the package
# installed offline (pip --no-build-isolation --no-index), then its pytest
# tests, which compare every call with the CLI's CSV (python/tests).
build=${1:-build}
top=$(cd "$(dirname "$0")/../.." && pwd)
. "$top/tests/lib/check.sh"
case $build in /*) ;; *) build=$top/$build ;; esac
py=/usr/bin/python3
if ! [ -x $py ] || ! $py -c 'import numpy, pytest, setuptools, venv' 2>/dev/null; then
    echo "skip: Debian's python3 with numpy, pytest, setuptools and venv is" \
         "not installed (make deps installs it): the Python package is not tested"
    summary
    exit
fi
venv=$build/pyvenv
rm -rf "$venv"
tmp=$(mktemp -d /tmp/slabtrack-py-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
check "python3 -m venv --system-site-packages" $py -m venv --system-site-packages "$venv"
# build in a copy: setuptools writes build/ and *.egg-info next to the sources
cp -r "$top/python" "$tmp/src"
check "pip install --no-build-isolation --no-index ./python" \
    "$venv/bin/pip" install -q --no-build-isolation --no-index "$tmp/src"
export SLABTRACK_LIBRARY="$build/libslabtrack.so" SLABTRACK_CLI="$build/slabtrack"
check "the installed package imports and finds $SLABTRACK_LIBRARY" \
    "$venv/bin/python" -c 'import slabtrack, sys; sys.exit(slabtrack.version() != "0.4.0")'
cd "$tmp" || exit 1  # import the installed copy, not the source tree
soname=$(readelf -d "$build/libslabtrack.so" | sed -n 's/.*SONAME.*\[\(.*\)\]/\1/p')
check "without SLABTRACK_LIBRARY the loader asks the dynamic loader for the build's soname $soname" \
    env -u SLABTRACK_LIBRARY LD_LIBRARY_PATH="$build" "$venv/bin/python" -c \
    'import slabtrack._lib as l, sys; print("  loaded", l.PATH); sys.exit(l.PATH != sys.argv[1])' "$soname"
check "pytest python/tests (every call against the CLI's CSV)" \
    "$venv/bin/python" -m pytest -q -s -p no:cacheprovider "$top/python/tests"
summary
