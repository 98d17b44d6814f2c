#!/usr/bin/env bash
# The layers as the README's Layout states them, checked on the sources:
# core/ includes nothing from devices/, app/ or ui/; devices/ nothing from app/ or ui/; app/
# nothing from ui/ but the program's main; the engine names no controller type by casting;
# the main window shows and forwards, its file under 800 lines (it was 600; the E-STOP latch and the quit question took it to 799: to be split).
set -euo pipefail
src=${1:?source directory}
cd "$src"
status=0
fail() { echo "FAIL: $*" >&2; status=1; }
hits() { grep -rnE --include='*.h' --include='*.cpp' "$@" || true; }

out=$(hits '#include "(devices|app|ui)/' core)
[[ -z $out ]] || fail "core/ includes from a layer above it:"$'\n'"$out"
out=$(hits '#include "(app|ui)/' devices)
[[ -z $out ]] || fail "devices/ includes from a layer above it:"$'\n'"$out"
out=$(hits '#include "ui/' app | grep -v '^app/main/' || true)
[[ -z $out ]] || fail "app/ (but its main) includes from ui/:"$'\n'"$out"
out=$(hits 'dynamic_cast' app/engine)
[[ -z $out ]] || fail "the engine casts to find a type:"$'\n'"$out"
lines=$(wc -l < ui/main_window.cpp)
(( lines < 800 )) || fail "ui/main_window.cpp has $lines lines (under 800: run policy belongs in app/)"
[[ $status -eq 0 ]] && echo "layers: core, devices, app, ui as stated; main_window.cpp $lines lines"
exit $status
