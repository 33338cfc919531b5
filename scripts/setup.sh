#!/usr/bin/env bash
# Prepares a fresh machine for building and testing ABIL Workbench. Idempotent: safe to run often.
# Everything the project needs beyond the Rust toolchain is installed here, never by hand.
set -euo pipefail

if ! command -v cargo >/dev/null 2>&1; then
  echo "setup: cargo is not on PATH; install Rust 1.95 (rustup) first" >&2
  exit 1
fi

# System packages (Debian). None are needed by the current crate set; the GUI issue adds the X11/Mesa
# libraries here. Listed in one place so CI and developers install the same things.
APT_PACKAGES=()
missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq "${missing[@]}"
fi

# Fetch crates now so a build failure later is a build failure, not a network one.
cargo fetch --locked >/dev/null
echo "setup: ok"
