#!/usr/bin/env bash
# Builds the second, independent FMI 2.0 importer (rust_fmi_run, on the `fmi`
# crate) in release mode and prints the path of its binary on the last line.
#
# The `fmi` crate's sys crate generates its FMI bindings with bindgen, which
# loads libclang at build time. Debian's libclang-dev provides it (and clang's
# own headers such as stddef.h, which the FMI headers include); it is installed
# here when no libclang is found, as root with apt-get.
#
# Usage: tests/importers/rust_fmi/run.sh            (build, print the binary)
#        RUST_FMI_OFFLINE=1 tests/importers/rust_fmi/run.sh   (cargo --offline)
set -euo pipefail
cd "$(dirname "$0")"

fail() {
  printf 'rust_fmi run.sh: %s\n' "$*" >&2
  exit 1
}

# The libclang that clang-sys (bindgen's loader) would find: LIBCLANG_PATH, or
# the system library directories it searches. libclang-cpp is a different
# library (the C++ API) and does not count.
have_libclang() {
  local candidates=()
  if [ -n "${LIBCLANG_PATH:-}" ]; then
    candidates+=("$LIBCLANG_PATH"/libclang.so* "$LIBCLANG_PATH"/libclang-[0-9]*.so*)
  fi
  candidates+=(/usr/lib/llvm-*/lib/libclang.so* /usr/lib/llvm-*/lib/libclang-[0-9]*.so*
    /usr/lib*/*/libclang.so* /usr/lib*/*/libclang-[0-9]*.so* /usr/local/lib*/libclang.so*)
  local f
  for f in "${candidates[@]}"; do
    [ -e "$f" ] && return 0
  done
  return 1
}

# apt-get's output goes to a log, shown only if the install fails.
apt_log="${TMPDIR:-/tmp}/rust_fmi_apt.log"
apt_install() {
  apt-get install -y -q --no-install-recommends libclang-dev >"$apt_log" 2>&1
}

if ! have_libclang; then
  printf 'rust_fmi run.sh: no libclang found; installing libclang-dev with apt-get\n' >&2
  command -v apt-get >/dev/null ||
    fail "no libclang and no apt-get: install libclang (e.g. libclang-dev) or set LIBCLANG_PATH"
  [ "$(id -u)" = 0 ] ||
    fail "no libclang, and installing libclang-dev needs root: run 'apt-get install libclang-dev' or set LIBCLANG_PATH"
  export DEBIAN_FRONTEND=noninteractive
  if ! apt_install; then
    # A machine whose package lists are missing or stale: refresh them once.
    apt-get update -q >"$apt_log" 2>&1 || { tail -20 "$apt_log" >&2; fail "apt-get update failed"; }
    apt_install || { tail -20 "$apt_log" >&2; fail "apt-get install libclang-dev failed"; }
  fi
  have_libclang || fail "libclang-dev installed but no libclang found"
  printf 'rust_fmi run.sh: libclang-dev installed\n' >&2
fi

offline=()
[ -n "${RUST_FMI_OFFLINE:-}" ] && offline=(--offline)

# Its own Cargo.lock (--locked: exactly the versions that were tested) and its
# own target directory, whatever CARGO_TARGET_DIR the caller has.
export CARGO_TARGET_DIR="$PWD/target"
cargo build --release --locked --quiet "${offline[@]}" >&2 ||
  fail "cargo build of tests/importers/rust_fmi failed (see above)"

bin="$CARGO_TARGET_DIR/release/rust_fmi_run"
[ -x "$bin" ] || fail "built, but $bin is missing"
printf '%s\n' "$bin"
