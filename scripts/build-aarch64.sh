#!/usr/bin/env bash
# Build sacpid for the robot's ARM computer (Jetson, Raspberry Pi 4/5: aarch64 Linux) on an
# x86-64 Debian/Ubuntu machine, with the stripped `robot` profile. Needs the Rust target and
# a cross linker:
#   rustup target add aarch64-unknown-linux-gnu
#   sudo apt-get install gcc-aarch64-linux-gnu libc6-dev-arm64-cross   # qemu-user to test
# The binary: target/aarch64-unknown-linux-gnu/robot/sacpid (copy it and models/ to the robot).
set -euo pipefail
cd "$(dirname "$0")/.."
TARGET=aarch64-unknown-linux-gnu
rustup target list --installed 2>/dev/null | grep -qx "$TARGET" || rustup target add "$TARGET"
command -v aarch64-linux-gnu-gcc >/dev/null || {
  echo "aarch64-linux-gnu-gcc not found: apt-get install gcc-aarch64-linux-gnu libc6-dev-arm64-cross" >&2
  exit 2
}
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc
export CC_aarch64_unknown_linux_gnu=aarch64-linux-gnu-gcc
export AR_aarch64_unknown_linux_gnu=aarch64-linux-gnu-ar
cargo build --profile robot --target "$TARGET" --bin sacpid "$@"
ls -l "target/$TARGET/robot/sacpid"
