#!/usr/bin/env bash
# Checks of the package and what is installed with it; one check per call:
#   check_package.sh deb|metainfo|man|completion|docs|user-presets
# SOURCE_DIR and BUILD_DIR are given by CTest (tests/package/CMakeLists.txt).
set -euo pipefail
: "${SOURCE_DIR:?}" "${BUILD_DIR:?}"
fail() { echo "FAIL: $*" >&2; exit 1; }
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
export QT_QPA_PLATFORM=offscreen

case "$1" in
deb)
    # CPack's Debian package, its computed dependencies, installed into a scratch root
    # (dpkg -x: no root, nothing on the machine changes) and run from there.
    (cd "$BUILD_DIR" && cpack -G DEB -B "$scratch/out" >"$scratch/cpack.log" 2>&1) ||
        { cat "$scratch/cpack.log"; fail "cpack -G DEB"; }
    deb=$(ls "$scratch"/out/riasmc-tuner_*.deb)
    depends=$(dpkg-deb -f "$deb" Depends)
    echo "Depends: $depends"
    for lib in libqt6core6 libqt6gui6 libqt6widgets6 libqt6charts6 libqt6serialport6 libc6 libstdc++6; do
        [[ $depends == *"$lib"* ]] || fail "Depends lacks $lib (dpkg-shlibdeps): $depends"
    done
    dpkg-deb -c "$deb" >"$scratch/contents"
    for f in ./usr/bin/riasmc-tuner ./usr/bin/riasmc-serial-sim ./usr/bin/riasmc-ethercat-sim \
             ./usr/lib/riasmc-tuner/plugins/riasmc_device_sim.so \
             ./usr/lib/riasmc-tuner/riasmc_pagmo.so \
             ./usr/share/doc/riasmc-tuner/LICENSE ./usr/share/doc/riasmc-tuner/README.md \
             ./usr/share/doc/riasmc-tuner/docs/csv-format.md \
             ./usr/share/riasmc-tuner/presets/sma-setpoint-500g.json \
             ./usr/share/riasmc-tuner/tools/riasmc_run.py \
             ./usr/share/riasmc-tuner/tools/riasmc_load_run.m \
             ./usr/share/man/man1/riasmc-tuner.1 \
             ./usr/share/bash-completion/completions/riasmc-tuner \
             ./usr/share/metainfo/io.github.riasmc.Tuner.metainfo.xml \
             ./usr/share/applications/riasmc-tuner.desktop; do
        grep -q " $f\(\.gz\)\?\$" "$scratch/contents" || fail "$f is not in the package"
    done
    for f in ./usr/share/doc/riasmc-tuner/copyright ./usr/share/doc/riasmc-tuner/changelog.Debian.gz \
             ./usr/share/man/man1/riasmc-tuner.1.gz; do
        grep -q " $f\$" "$scratch/contents" || fail "$f is not in the package"
    done
    # lintian: no error (copyright, changelog, compressed man pages, hardening, ...).
    if command -v lintian >/dev/null; then
        lintian --allow-root --no-tag-display-limit "$deb" >"$scratch/lintian.log" 2>&1 || true
        cat "$scratch/lintian.log"
        ! grep -q '^E:' "$scratch/lintian.log" || fail "lintian reports errors"
        ! grep -qE 'hardening-no-(bindnow|relro)' "$scratch/lintian.log" || fail "not linked hardened"
    else
        fail "lintian is not installed (./quickstart installs it)"
    fi
    root="$scratch/root"
    dpkg -x "$deb" "$root"
    unset RIASMC_PLUGIN_PATH # the installed program finds its own plugins
    tuner="$root/usr/bin/riasmc-tuner"
    out=$("$tuner" --version) || fail "--version"
    [[ $out == "riasmc-tuner "* ]] || fail "--version printed: $out"
    devices=$("$tuner" devices) || fail "devices"
    echo "$devices"
    grep -q "^sim.*$root/usr/lib/riasmc-tuner/plugins/riasmc_device_sim.so" <<<"$devices" ||
        fail "the installed sim plugin was not found: $devices"
    (cd "$scratch" && "$tuner" run --preset sma-setpoint-500g --set scenario.duration_s=2 \
        --csv installed.csv --metrics installed.json) || fail "run of a preset"
    [ "$(wc -l <"$scratch/installed.csv")" -eq 402 ] || fail "installed.csv: wrong row count"
    [ -s "$scratch/installed.meta.json" ] || fail "no sidecar"
    "$root/usr/bin/riasmc-serial-sim" --version | grep -q "^riasmc-serial-sim " || fail "serial-sim"
    "$root/usr/bin/riasmc-ethercat-sim" --version | grep -q "^riasmc-ethercat-sim " || fail "ethercat-sim"
    echo "package ok: $(basename "$deb"), $(stat -c %s "$deb") bytes"
    ;;
metainfo)
    appstreamcli validate --no-net "$SOURCE_DIR/resources/io.github.riasmc.Tuner.metainfo.xml"
    # The metainfo names the desktop file that is installed.
    grep -q '<launchable type="desktop-id">riasmc-tuner.desktop</launchable>' \
        "$SOURCE_DIR/resources/io.github.riasmc.Tuner.metainfo.xml" || fail "launchable"
    [ -f "$SOURCE_DIR/resources/riasmc-tuner.desktop" ] || fail "no desktop file"
    ;;
man)
    for p in riasmc-tuner riasmc-serial-sim riasmc-ethercat-sim; do
        page="$BUILD_DIR/man/$p.1"
        [ -s "$page" ] || fail "$page was not generated at build time (help2man)"
        grep -q '^\.TH "\?'"${p^^}" "$page" || fail "$page: no .TH header"
    done
    grep -q -- 'stream\\-rate' "$BUILD_DIR/man/riasmc-tuner.1" || fail "riasmc-tuner.1 lacks --stream-rate"
    for p in riasmc-tuner riasmc-serial-sim riasmc-ethercat-sim; do
        page="$BUILD_DIR/man/$p.1"
        for section in ENVIRONMENT FILES "EXIT STATUS"; do
            grep -q "^\.SH \"\?$section" "$page" || fail "$page has no $section section"
        done
        ! grep -q $'\xe2\x80\x94' "$page" || fail "$page has a raw em dash (man shows ???)"
        [ -s "$page.gz" ] || fail "$page.gz was not made"
    done
    if command -v man >/dev/null; then
        ! MANWIDTH=80 man -l "$BUILD_DIR/man/riasmc-tuner.1" 2>/dev/null | grep -q '???' ||
            fail "man -l shows ??? in riasmc-tuner.1"
    fi
    grep -q -- 'garbage' "$BUILD_DIR/man/riasmc-serial-sim.1" || fail "riasmc-serial-sim.1 lacks its options"
    # It renders (man -l reads it as man(1) would).
    if command -v man >/dev/null; then
        MANWIDTH=80 man -l "$BUILD_DIR/man/riasmc-tuner.1" 2>/dev/null | grep -q "riasmc-tuner" ||
            fail "man -l cannot render riasmc-tuner.1"
    fi
    ;;
completion)
    file="$SOURCE_DIR/resources/completion/riasmc-tuner"
    tuner="$BUILD_DIR/bin/riasmc-tuner"
    got=$(bash -c 'source "$0"; COMP_WORDS=(riasmc-tuner r); COMP_CWORD=1; _riasmc_tuner; printf "%s\n" "${COMPREPLY[@]}"' "$file")
    [[ $got == run ]] || fail "riasmc-tuner r<Tab> gave: $got"
    got=$(bash -c 'source "$0"; COMP_WORDS=("$1" run --st); COMP_CWORD=2; _riasmc_tuner; printf "%s\n" "${COMPREPLY[@]}"' "$file" "$tuner")
    grep -qx -- "--stream" <<<"$got" && grep -qx -- "--stream-rate" <<<"$got" || fail "run --st<Tab> gave: $got"
    got=$(bash -c 'source "$0"; COMP_WORDS=("$1" run --preset sma-set); COMP_CWORD=3; _riasmc_tuner; printf "%s\n" "${COMPREPLY[@]}"' "$file" "$tuner")
    grep -qx "sma-setpoint-500g" <<<"$got" || fail "--preset sma-set<Tab> gave: $got"
    # tune is a command, and tune --method offers the search methods (not identify's).
    got=$(bash -c 'source "$0"; COMP_WORDS=(riasmc-tuner tu); COMP_CWORD=1; _riasmc_tuner; printf "%s\n" "${COMPREPLY[@]}"' "$file")
    [[ $got == tune ]] || fail "riasmc-tuner tu<Tab> gave: $got"
    got=$(bash -c 'source "$0"; COMP_WORDS=(riasmc-tuner tune --bu); COMP_CWORD=2; _riasmc_tuner; printf "%s\n" "${COMPREPLY[@]}"' "$file")
    [[ $got == --budget ]] || fail "tune --bu<Tab> gave: $got"
    got=$(bash -c 'source "$0"; COMP_WORDS=(riasmc-tuner tune --method ""); COMP_CWORD=3; _riasmc_tuner; printf "%s " "${COMPREPLY[@]}"' "$file")
    [[ $got == "nsga2 cmaes moead lhs " ]] || fail "tune --method <Tab> gave: $got"
    got=$(bash -c 'source "$0"; COMP_WORDS=(riasmc-tuner identify --method ""); COMP_CWORD=3; _riasmc_tuner; printf "%s " "${COMPREPLY[@]}"' "$file")
    [[ $got == "rls ls " ]] || fail "identify --method <Tab> gave: $got"
    sim="$BUILD_DIR/bin/riasmc-serial-sim"
    if [ -x "$sim" ]; then
        got=$(bash -c 'source "$0"; COMP_WORDS=("$1" --gar); COMP_CWORD=1; _riasmc_sim_options; printf "%s\n" "${COMPREPLY[@]}"' "$file" "$sim")
        grep -qx -- "--garbage" <<<"$got" || fail "riasmc-serial-sim --gar<Tab> gave: $got"
    fi
    ;;
docs)
    # Everything a user needs is in the repository: no path outside it, every relative link
    # of README.md and docs/*.md resolves to a file of the repository.
    cd "$SOURCE_DIR"
    bad=$(grep -nE '(\.\./)+shared/|/work/|shared/(spec|reference|design)/' README.md docs/*.md || true)
    [ -z "$bad" ] || fail "references outside the repository:\n$bad"
    status=0
    for f in README.md docs/*.md; do
        dir=$(dirname "$f")
        while IFS= read -r link; do
            target=${link%%#*}
            [ -z "$target" ] && continue
            case $target in http://*|https://*|mailto:*) continue ;; esac
            [ -e "$dir/$target" ] || { echo "$f: broken link $link" >&2; status=1; }
        done < <(grep -oE '\]\([^)]+\)' "$f" | sed -E 's/^\]\((.*)\)$/\1/')
    done
    [ $status -eq 0 ] || fail "broken links"
    for topic in docs/csv-format.md docs/algorithm.md docs/plant-models.md; do
        [ -s "$topic" ] || fail "$topic is missing"
    done
    grep -q "sigma_hat" docs/csv-format.md && grep -q "Dead zone" docs/algorithm.md &&
        grep -q "paper-section5" docs/plant-models.md || fail "docs lack their topics"
    ;;
user-presets)
    # A preset in $XDG_DATA_HOME/riasmc-tuner/presets is listed and runs by name.
    export XDG_DATA_HOME="$scratch/data"
    mkdir -p "$XDG_DATA_HOME/riasmc-tuner/presets"
    sed 's/"name": *"[^"]*"/"name": "my-lab"/' "$SOURCE_DIR/resources/presets/paper-section5.json" \
        >"$XDG_DATA_HOME/riasmc-tuner/presets/my-lab.json"
    tuner="$BUILD_DIR/bin/riasmc-tuner"
    list=$("$tuner" presets)
    grep -q "^my-lab	.*\[user preset\]" <<<"$list" || fail "presets does not list my-lab: $list"
    grep -q "^paper-section5	" <<<"$list" || fail "built-in presets missing"
    (cd "$scratch" && "$tuner" run --preset my-lab --set scenario.steps=10 --csv mine.csv) ||
        fail "run --preset my-lab"
    grep -q '"preset": "my-lab"' "$scratch/mine.meta.json" || fail "the sidecar names another preset"
    # A user preset's name with control characters is listed escaped, never raw.
    : >"$XDG_DATA_HOME/riasmc-tuner/presets/bad"$'\e[2J\a'".json"
    list=$("$tuner" presets)
    ! grep -q $'[\x01-\x08\x0b-\x1f\x7f]' <<<"$list" || fail "presets printed control characters raw"
    grep -q '^bad\\u001b\[2J\\u0007' <<<"$list" || fail "the control characters are not escaped: $list"
    rm "$XDG_DATA_HOME/riasmc-tuner/presets/bad"$'\e[2J\a'".json"
    out=$("$tuner" run --preset nobody 2>&1) && fail "an unknown preset ran"
    grep -q "$XDG_DATA_HOME/riasmc-tuner/presets" <<<"$out" || fail "the error does not say where user presets go: $out"
    ;;
*)
    fail "unknown check $1"
    ;;
esac
echo "ok: $1"
