#!/bin/sh
# Builds a libFuzzer target with clang++ and runs it for a fixed number of inputs.
# usage: run_libfuzzer.sh CLANGXX REPO OUTDIR RUNS TARGET.cpp [SOURCE.cpp ...]
#   (paths relative to REPO; the target's name is TARGET.cpp's base name)
set -e
CXX="$1"; REPO="$2"; OUT="$3"; RUNS="$4"; TARGET="$5"
shift 5
if [ -z "$CXX" ] || ! command -v "$CXX" >/dev/null 2>&1; then
    echo "clang++ not found: libFuzzer target SKIPPED"; exit 77
fi
NAME=$(basename "$TARGET" .cpp)
mkdir -p "$OUT/$NAME.corpus"
SOURCES="$REPO/$TARGET"
for s in "$@"; do SOURCES="$SOURCES $REPO/$s"; done
# shellcheck disable=SC2086
"$CXX" -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
    -I"$REPO" $SOURCES -o "$OUT/$NAME" || {
    echo "clang++ cannot build with -fsanitize=fuzzer here: libFuzzer target SKIPPED"; exit 77; }
"$OUT/$NAME" -seed=1 -runs="$RUNS" -max_len=512 "$OUT/$NAME.corpus"
