#!/usr/bin/env bash
# Prepares a fresh machine for building and testing ABIL Workbench. Idempotent: safe to run often.
# Everything the project needs beyond the Rust toolchain is installed here, never by hand.
set -euo pipefail

if ! command -v cargo >/dev/null 2>&1; then
  echo "setup: cargo is not on PATH; install Rust 1.95 (rustup) first" >&2
  exit 1
fi

# System packages (Debian), in one place so CI and developers install the same things:
# the X11 / Mesa (software OpenGL) libraries the workbench window loads at run time, and Xvfb +
# ImageMagick for headless screenshots (scripts/screenshots.sh), Vulkan on the CPU (lavapipe) for the
# Rerun viewer. The build and the tests need none.
APT_PACKAGES=(libgl1-mesa-dri libegl1 libxkbcommon-x11-0 libx11-xcb1 libxcursor1 libxrandr2 libxi6
  xvfb xauth imagemagick mesa-vulkan-drivers libvulkan1)
missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# Fetch crates now so a build failure later is a build failure, not a network one.
cargo fetch --locked >/dev/null
echo "setup: ok"
