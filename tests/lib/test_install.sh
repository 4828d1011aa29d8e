#!/bin/sh
# tests/lib/test_install.sh BUILD — `make install` into a temporary prefix
# and use the installed copy as a C user would: pkg-config from that prefix,
# examples/receptance_force.c compiled and linked against the installed .so
# (and the .a with --static), its receptance and wheel-1 force compared with
# the CLI's CSVs for the same case and grid; the umbrella header compiled as
# C++; DESTDIR staging; `make uninstall` leaves nothing behind.
build=${1:-build}
top=$(cd "$(dirname "$0")/../.." && pwd)
. "$top/tests/lib/check.sh"
tmp=$(mktemp -d /tmp/slabtrack-install-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
mk() { ${MAKE:-make} --no-print-directory -s -C "$top" BUILD="$build" "$@" >/dev/null; }
case=cases/crts3_geotextile.ini
grid="solver.fmin=10 solver.fmax=1000 solver.df=10"

# The soname the version rule gives (docs/LIBRARY.md), from the header's
# macros: libslabtrack.so.0.MINOR before 1.0, libslabtrack.so.MAJOR after.
macro() { sed -n "s/^#define ST_VERSION_$1 *\([0-9][0-9]*\).*/\1/p" "$top/include/slabtrack.h"; }
major=$(macro MAJOR); minor=$(macro MINOR); patch=$(macro PATCH)
if [ "$major" = 0 ]; then want=libslabtrack.so.0.$minor; else want=libslabtrack.so.$major; fi

check "make install PREFIX=$prefix" mk install PREFIX="$prefix"
for f in bin/slabtrack lib/libslabtrack.a lib/libslabtrack.so lib/$want \
         lib/libslabtrack.so.$major.$minor.$patch \
         include/slabtrack.h include/slabtrack_power.h lib/pkgconfig/slabtrack.pc \
         share/man/man1/slabtrack.1; do
    check "installed $f" test -e "$prefix/$f"
done
so=$(readlink "$prefix/lib/$want")
soname=$(readelf -d "$prefix/lib/$so" 2>/dev/null | sed -n 's/.*SONAME.*\[\(.*\)\]/\1/p')
check "soname of $so is $want, the 0.x rule for $major.$minor.$patch ($soname)" \
    test "$soname" = "$want"
check "pkg-config's version is the header's ($major.$minor.$patch)" \
    test "$(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config --modversion slabtrack)" = "$major.$minor.$patch"

export PKG_CONFIG_PATH="$prefix/lib/pkgconfig"
flags=$(pkg-config --cflags --libs slabtrack)
echo "  pkg-config --cflags --libs slabtrack: $flags"
check "pkg-config finds slabtrack $(pkg-config --modversion slabtrack)" \
    test -n "$flags"
check "cc examples/receptance_force.c \$(pkg-config --cflags --libs slabtrack)" \
    cc -Wall -Wextra -Werror "$top/examples/receptance_force.c" $flags \
       -o "$tmp/rf_shared"
sflags=$(pkg-config --static --libs slabtrack | sed 's/-lslabtrack//')
check "the same linked statically (pkg-config --static)" \
    cc "$top/examples/receptance_force.c" $(pkg-config --cflags slabtrack) \
       "$prefix/lib/libslabtrack.a" $sflags -o "$tmp/rf_static"
lib=$(LD_LIBRARY_PATH="$prefix/lib" ldd "$tmp/rf_shared" | awk '/libslabtrack/ {print $3}')
check "the example runs on the installed .so ($lib)" \
    test "$lib" = "$prefix/lib/$want"

cd "$top" || exit 1
# shellcheck disable=SC2086
LD_LIBRARY_PATH="$prefix/lib" "$tmp/rf_shared" $case 3.115 $grid > "$tmp/ex.csv"
check "example (shared) ran" test -s "$tmp/ex.csv"
# shellcheck disable=SC2086
"$tmp/rf_static" $case 3.115 $grid > "$tmp/ex_static.csv"
check "example (static) gives the same bytes as (shared)" cmp -s "$tmp/ex.csv" "$tmp/ex_static.csv"
sets=$(for s in $grid; do printf -- '--set %s ' "$s"; done)
# shellcheck disable=SC2086
"$prefix/bin/slabtrack" receptance $case --force-at 3.115 $sets -o "$tmp/rec.csv"
# shellcheck disable=SC2086
"$prefix/bin/slabtrack" force $case $sets -o "$tmp/force.csv"
check "example receptance = slabtrack receptance --force-at 3.115 (re, im)" \
    awk -v cols="1:1,2:2,3:3" -v rtol=1e-9 -f tests/lib/csv_close.awk "$tmp/ex.csv" "$tmp/rec.csv"
check "example wheel-1 force = slabtrack force (w1_re, w1_im, w1_psd)" \
    awk -v cols="1:1,4:2,5:3,6:4" -v rtol=1e-9 -f tests/lib/csv_close.awk "$tmp/ex.csv" "$tmp/force.csv"

if command -v c++ >/dev/null 2>&1; then
    cat > "$tmp/cxx.cpp" <<'CXX'
#include <complex>
#include <cstdio>
#include <slabtrack.h>
int main()
{
    st_case c;
    st_case_reference(&c);
    st_error e;
    st_track *t;
    if (st_track_alloc(&c, &t, &e) != ST_OK)
        return 1;
    st_rec_ws *ws = st_rec_ws_alloc(t, 1);
    st_point p = {3.115, ST_RAIL_LEFT};
    std::complex<double> a;
    int rc = st_receptance_eval(t, 100.0, ST_LOAD_SYMMETRIC, &p, 1, &p, 1, ws,
                                reinterpret_cast<st_complex *>(&a), &e);
    std::printf("%d %.9e %.9e %s\n", rc, a.real(), a.imag(), st_version());
    st_rec_ws_free(ws);
    st_track_free(t);
    return rc;
}
CXX
    check "C++: the umbrella header compiles (-Wall -Wextra -pedantic) and links" \
        c++ -std=c++11 -Wall -Wextra -pedantic -Werror "$tmp/cxx.cpp" $flags -o "$tmp/cxx"
    out=$(LD_LIBRARY_PATH="$prefix/lib" "$tmp/cxx")
    echo "  C++ receptance at 100 Hz of the reference case: $out"
    check "C++ call returns ST_OK, version $(pkg-config --modversion slabtrack)" \
        test "${out%% *}" = 0 -a "${out##* }" = "$(pkg-config --modversion slabtrack)"
else
    echo "skip: no C++ compiler (c++), the C++ header check is not run"
fi

check "make uninstall PREFIX=$prefix" mk uninstall PREFIX="$prefix"
left=$(find "$prefix" ! -type d | wc -l)
check "nothing left after uninstall ($left files)" test "$left" = 0
check "make install DESTDIR=$tmp/stage PREFIX=/usr" \
    mk install DESTDIR="$tmp/stage" PREFIX=/usr
check "staged under DESTDIR, .pc says prefix=/usr" \
    grep -qx 'prefix=/usr' "$tmp/stage/usr/lib/pkgconfig/slabtrack.pc"
check "make uninstall DESTDIR=... PREFIX=/usr" \
    mk uninstall DESTDIR="$tmp/stage" PREFIX=/usr
left=$(find "$tmp/stage" ! -type d | wc -l)
check "nothing left in DESTDIR ($left files)" test "$left" = 0
summary
