#!/usr/bin/env bash
# Memory check of the release library (./test.sh runs it; docs/RELIABILITY.md
# says what it covers). tests/c/memory_check.c drives both FMUs through the C
# API: MEMORY_CYCLES instantiate/initialize/step/free life cycles,
# MEMORY_STATES FMU-state get/serialize/deserialize/set/free cycles and
# MEMORY_ME_CYCLES Model Exchange life cycles (a few hundred explicit Euler
# steps with event iterations, an FMU-state round trip, fmi2Reset) per FMU.
#
# 1. valgrind (memcheck) on the release library as cargo fmu builds it:
#    no invalid read or write, no use of uninitialised memory, no invalid or
#    double free, and "definitely lost: 0" / "indirectly lost: 0".
# 2. The driver built with gcc -fsanitize=address,undefined against the same
#    release library: checks the C side, and through ASan's malloc the heap of
#    the whole process (leaks, double and invalid frees); the Rust code itself
#    is not instrumented there.
# 3. If a nightly toolchain is installed (rustup toolchain nightly), the
#    library itself is rebuilt with -Zsanitizer=address (release, std not
#    instrumented) and the driver runs against it. Skipped, and said so,
#    without nightly or with MEMORY_RUST_ASAN=0.
set -euo pipefail
cd "$(dirname "$0")/.."

cycles=${MEMORY_CYCLES:-10000}
states=${MEMORY_STATES:-2000}
me_cycles=${MEMORY_ME_CYCLES:-40}
out=target/memory-check
mkdir -p "$out"

cargo build --release --lib --quiet
lib=target/release/libmr_suspension.so
# The header (fmu-runtime's build script) and the model descriptions (the
# model crate's build script) written with this library.
header=$(ls -t target/release/build/fmu-runtime-*/out/fmu_runtime_fmi2.h | head -n 1)
include=$(dirname "$header")
gen=$(dirname "$(ls -t target/release/build/mr-suspension-fmu-*/out/MRDamper.xml | head -n 1)")
guid() { sed -n 's/.*<fmiModelDescription[^>]* guid="\([^"]*\)".*/\1/p' "$gen/$1.xml"; }
damper=$(guid MRDamper)
car=$(guid QuarterCar)
# Model Exchange: the number of continuous states (the derivative= attributes)
# and of event indicators of each model.
states_of() { grep -o ' derivative="' "$gen/$1.xml" | wc -l; }
indicators_of() { sed -n 's/.*<fmiModelDescription[^>]* numberOfEventIndicators="\([0-9]*\)".*/\1/p' "$gen/$1.xml"; }
me_sizes="$(states_of MRDamper) $(indicators_of MRDamper) $(states_of QuarterCar) $(indicators_of QuarterCar)"
for g in "$damper" "$car"; do
  grep -qF "$g" "$lib" || { echo "memory_check: $gen does not belong to $lib"; exit 1; }
done

compile() { # output, extra flags..., library directory last
  local exe=$1 dir=${!#}
  gcc -std=c11 -Wall -Wextra -Werror -O1 -g "${@:2:$#-2}" -I "$include" tests/c/memory_check.c -o "$exe" \
    -L "$dir" -lmr_suspension -Wl,-rpath,"$(realpath "$dir")" -Wl,--disable-new-dtags -lm
}

echo "memory_check: valgrind, $cycles life cycles, $states state cycles and $me_cycles Model Exchange cycles per FMU"
compile "$out/memory_check" "$(dirname "$lib")"
log=$out/valgrind.log
set +e
env -u LD_LIBRARY_PATH valgrind --error-exitcode=99 --leak-check=full \
  --show-leak-kinds=definite,indirect,possible --errors-for-leak-kinds=definite,indirect \
  --log-file="$log" "$out/memory_check" "$damper" "$car" "$cycles" "$states" "$me_cycles" $me_sizes
status=$?
set -e
grep -E "ERROR SUMMARY|definitely lost|indirectly lost|possibly lost|still reachable|in use at exit|All heap blocks" "$log" | sed 's/^==[0-9]*== */  valgrind: /'
if [ "$status" -ne 0 ]; then
  echo "memory_check: valgrind failed (exit $status), see $log"
  exit 1
fi
grep -q "ERROR SUMMARY: 0 errors" "$log" || { echo "memory_check: valgrind found errors, see $log"; exit 1; }
if ! grep -q "All heap blocks were freed" "$log"; then
  grep -q "definitely lost: 0 bytes in 0 blocks" "$log" || { echo "memory_check: a leak, see $log"; exit 1; }
  grep -q "indirectly lost: 0 bytes in 0 blocks" "$log" || { echo "memory_check: a leak, see $log"; exit 1; }
fi

echo "memory_check: gcc -fsanitize=address,undefined driver against the release library"
compile "$out/memory_check_asan" -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all \
  "$(dirname "$lib")"
ASAN_OPTIONS=detect_leaks=1:halt_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  env -u LD_LIBRARY_PATH "$out/memory_check_asan" "$damper" "$car" "$cycles" "$states" "$me_cycles" $me_sizes

if [ "${MEMORY_RUST_ASAN:-1}" != 0 ] && rustup run nightly rustc --version >/dev/null 2>&1; then
  echo "memory_check: the library built with nightly -Zsanitizer=address"
  RUSTFLAGS="-Zsanitizer=address -Cunsafe-allow-abi-mismatch=sanitizer" CARGO_TARGET_DIR=target/asan \
    cargo +nightly build --release --lib --quiet --target x86_64-unknown-linux-gnu
  asan_dir=target/asan/x86_64-unknown-linux-gnu/release
  compile "$out/memory_check_rust_asan" -fsanitize=address -fno-omit-frame-pointer "$asan_dir"
  ASAN_OPTIONS=detect_leaks=1:halt_on_error=1 \
    env -u LD_LIBRARY_PATH "$out/memory_check_rust_asan" "$damper" "$car" "$cycles" "$states" "$me_cycles" $me_sizes
else
  echo "memory_check: no nightly toolchain (or MEMORY_RUST_ASAN=0): the Rust code was not built with AddressSanitizer"
fi
echo "memory_check: ok"
