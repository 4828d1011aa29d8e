#!/bin/sh
# scripts/install-deps.sh — install the Debian packages slabtrack needs to
# build, test, run and install (`make deps`; CI's .ci/run calls it).  Only
# what scripts/check-deps.sh reports missing is installed.  Run as root (CI
# is) or with sudo.
set -e
cd "$(dirname "$0")/.."
need=$(sh scripts/check-deps.sh --packages all) || true
[ -z "$need" ] && { echo "install-deps: everything is installed"; exit 0; }
echo "install-deps: installing $need" >&2
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
# shellcheck disable=SC2086
$SUDO apt-get install -y -qq --no-install-recommends $need
