#!/usr/bin/env bash
# The layers as the README's Layout states them, checked on the sources:
# core/ includes nothing from devices/, app/ or ui/; devices/ nothing from app/ or ui/; app/
# nothing from ui/ but the program's main; the engine names no controller type by casting;
# the main window shows and forwards: each of its files (main_window*.cpp: the window, its
# E-STOP and quit, its files) under 600 lines, as every other file of ui/ but two that still
# hold several concerns and are to be split (listed below, each held near its present size).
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
declare -A toSplit=([ui/tuning_panel.cpp]=1350 [ui/param_editor.cpp]=900)
sizes=""
for f in ui/*.cpp; do
    lines=$(wc -l < "$f")
    limit=${toSplit[$f]:-600}
    (( lines < limit )) || fail "$f has $lines lines (under $limit: run policy belongs in app/, a concern of its own in a file of its own)"
    [[ $f == ui/main_window*.cpp ]] && sizes+=" ${f#ui/} $lines"
done
[[ $status -eq 0 ]] && echo "layers: core, devices, app, ui as stated; lines:$sizes"
exit $status
