#!/bin/sh
# Builds the libFuzzer target with clang++ and runs it for a fixed number of inputs.
# usage: run_libfuzzer.sh CLANGXX REPO OUTDIR RUNS
set -e
CXX="$1"; REPO="$2"; OUT="$3"; RUNS="$4"
if [ -z "$CXX" ] || ! command -v "$CXX" >/dev/null 2>&1; then
    echo "clang++ not found: libFuzzer target SKIPPED"; exit 77
fi
mkdir -p "$OUT/corpus"
C="$REPO/devices/serial/codec"
"$CXX" -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -I"$REPO" \
    "$REPO/tests/serial/fuzz_frame_decoder.cpp" "$C/crc16.cpp" "$C/cobs.cpp" \
    "$C/frame_encoder.cpp" "$C/frame_decoder.cpp" -o "$OUT/fuzz_frame_decoder" || {
    echo "clang++ cannot build with -fsanitize=fuzzer here: libFuzzer target SKIPPED"; exit 77; }
"$OUT/fuzz_frame_decoder" -seed=1 -runs="$RUNS" -max_len=512 "$OUT/corpus"
