#!/usr/bin/env bash
# Prepares a fresh machine for building and testing ABIL Workbench. Idempotent: safe to run often.
# Everything the project needs beyond the Rust toolchain is installed here, never by hand.
#
# Two groups of Debian packages:
# - build tools (required): a C compiler, make and pkg-config, since rerun's dependency tree compiles
#   C (`ring`, `aws-lc-sys`); when they are missing and cannot be installed, setup fails.
# - display (optional): the X11 / Mesa (software OpenGL) libraries the workbench window loads at run
#   time, Xvfb + ImageMagick for headless screenshots (scripts/screenshots.sh), Vulkan on the CPU
#   (lavapipe) for the Rerun viewer. The build and the tests need none of them, so when apt is not
#   there (or fails) setup warns and goes on. `ABIL_SETUP_DISPLAY=0` skips them.
# And, only with `ABIL_SETUP_VIEWER=1`, the Rerun viewer itself from PyPI.
set -euo pipefail

if ! command -v cargo >/dev/null 2>&1; then
  echo "setup: cargo is not on PATH; install Rust 1.95 (rustup) first" >&2
  exit 1
fi

BUILD_PACKAGES=(gcc g++ make pkg-config)
DISPLAY_PACKAGES=(libgl1-mesa-dri libegl1 libxkbcommon-x11-0 libx11-xcb1 libxcursor1 libxrandr2 libxi6
  xvfb xauth imagemagick mesa-vulkan-drivers libvulkan1)

have_apt() { command -v apt-get >/dev/null 2>&1 && command -v dpkg >/dev/null 2>&1; }
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
updated=0
# apt_install PACKAGE...: installs the ones dpkg does not know; returns non-zero on failure.
apt_install() {
  local missing=()
  for p in "$@"; do
    dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  if [ $updated -eq 0 ]; then
    $SUDO apt-get update -qq || return 1
    updated=1
  fi
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

# Build tools: what matters is a working cc, c++ and pkg-config, however they got there.
if ! command -v cc >/dev/null 2>&1 || ! command -v c++ >/dev/null 2>&1 || ! command -v make >/dev/null 2>&1 \
   || ! command -v pkg-config >/dev/null 2>&1; then
  if ! have_apt || ! apt_install "${BUILD_PACKAGES[@]}"; then
    echo "setup: a C toolchain (cc, c++, make, pkg-config) is needed to build rerun's dependencies;" \
         "install ${BUILD_PACKAGES[*]} (or your system's equivalents)" >&2
    exit 1
  fi
fi

if [ "${ABIL_SETUP_DISPLAY:-1}" != "0" ]; then
  if ! have_apt; then
    echo "setup: warning: no apt; skipping the display packages (the window and screenshots need" \
         "them, the build and the tests do not)" >&2
  elif ! apt_install "${DISPLAY_PACKAGES[@]}"; then
    echo "setup: warning: could not install the display packages (${DISPLAY_PACKAGES[*]});" \
         "the build and the tests do not need them" >&2
  fi
fi

# The Rerun viewer (optional, `ABIL_SETUP_VIEWER=1`): the `rerun` binary that opens the recordings
# and takes the viewer's screenshot in scripts/screenshots.sh, from PyPI at the SDK's version.
if [ "${ABIL_SETUP_VIEWER:-0}" = "1" ] && ! command -v rerun >/dev/null 2>&1; then
  if command -v python3 >/dev/null 2>&1; then
    echo "setup: installing the Rerun viewer (rerun-sdk 0.36.3)"
    python3 -m pip install --quiet "rerun-sdk==0.36.3" \
      || echo "setup: warning: could not install rerun-sdk; recordings still write, the viewer is missing" >&2
  else
    echo "setup: warning: no python3 for the Rerun viewer (pip install rerun-sdk==0.36.3)" >&2
  fi
fi

# Fetch crates now so a build failure later is a build failure, not a network one.
cargo fetch --locked >/dev/null
echo "setup: ok"
