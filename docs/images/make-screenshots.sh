#!/bin/sh
# Regenerates the GUI screenshots of the README: the main window after a run of a set-point
# preset and of a regulation preset (a load step), each at 1024x700 (the smallest size the
# window allows) and at 1600x1000; the Device tab with the simulated plant's form (at both
# sizes); the Tuning
# tab after a small search (its pick's run overlaid on the plots). Uses the display if there
# is one, else the offscreen platform (or run it under xvfb-run -a).
#
#   docs/images/make-screenshots.sh [path/to/riasmc-tuner]
set -eu
B=${1:-build/dev/bin/riasmc-tuner}
D=$(dirname "$0")
for size in 1024x700 1600x1000; do
    "$B" --screenshot "$D/gui-setpoint-$size.png" --duration 60 --size "$size"
    "$B" --screenshot "$D/gui-load-200g-$size.png" --duration 45 --size "$size" \
        --preset sma-load-200g
    "$B" --screenshot "$D/gui-tuning-$size.png" --duration 45 --size "$size" \
        --preset sma-load-200g --tab Tuning --tune 48
done
for size in 1024x700 1600x1000; do
    "$B" --screenshot "$D/gui-device-$size.png" --duration 45 --size "$size" \
        --preset sma-load-200g --tab Device
done
