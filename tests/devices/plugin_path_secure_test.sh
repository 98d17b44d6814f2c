#!/usr/bin/env bash
# Under file capabilities (AT_SECURE) no environment variable may choose the code that runs
# with them, and plugin files are checked like their folders. A copy of riasmc-tuner gets
# cap_net_raw+ep and runs as uid 65534:
#   1. RIASMC_PLUGIN_PATH with the fake plugin's folder: the fake backend is not listed;
#   2. QT_PLUGIN_PATH / QT_QPA_PLATFORM_PLUGIN_PATH with a world-writable folder holding a
#      planted platform plugin and QT_QPA_PLATFORM naming it: the plugin is never loaded
#      (it leaves a .loaded file when it is), `devices` and `run --plot` work offscreen;
#   3. in the trusted folder beside the executable (plugins/, root's all the way up), a
#      plugin file that is world-writable, owned by another user, or a symbolic link out of
#      the folder is refused; a root-owned 0644 one is loaded.
# Each check is made without the capability too, where the code must load (so it can fail).
# Usage: plugin_path_secure_test.sh BIN_DIR FAKE_PLUGIN_DIR PLANTED_PLUGIN_DIR. Exit 77 (skip)
# where setcap or setpriv are missing, or the file system refuses capabilities.
set -u
bin=$1 fake=$2 planted=$3
command -v setcap >/dev/null && command -v setpriv >/dev/null || { echo "SKIP: setcap/setpriv missing"; exit 77; }
[ "$(id -u)" -eq 0 ] || { echo "SKIP: needs root to set file capabilities"; exit 77; }
fail() { echo "FAIL: $*"; exit 1; }
work=$(mktemp -d /tmp/riasmc-secure.XXXXXX)
# The trusted folder must be root's up to /: beside the build's programs, not under /tmp.
trusted=$(mktemp -d "$bin/../secure.XXXXXX")
trap 'rm -rf "$work" "$trusted"' EXIT
chmod 755 "$work" "$trusted"
cp "$bin/riasmc-tuner" "$work/riasmc-tuner"
mkdir "$work/fake" && cp "$fake"/*.so "$work/fake/" && chmod -R a+rX "$work/fake"
# A world-writable plugin folder with the planted platform plugin (as a user would leave it).
mkdir -p "$work/qt/platforms" && cp "$planted"/*.so "$work/qt/platforms/planted.so"
chmod 777 "$work/qt" "$work/qt/platforms" && chmod 666 "$work/qt/platforms/planted.so"
mkdir "$work/out" && chmod 777 "$work/out"

as_nobody() { # ENV... -- PROGRAM ARGS...
  local envs=()
  while [ "$1" != -- ]; do envs+=("$1"); shift; done; shift
  env -i PATH=/usr/bin:/bin HOME=/ "${envs[@]}" \
    setpriv --reuid=65534 --regid=65534 --clear-groups "$@" 2>&1
}
qt_env=(QT_PLUGIN_PATH="$work/qt" QT_QPA_PLATFORM_PLUGIN_PATH="$work/qt/platforms" QT_QPA_PLATFORM=planted)
marker="$work/qt/platforms/planted.so.loaded"

# Without the capability the environment chooses (the checks below can fail).
plain=$(as_nobody RIASMC_PLUGIN_PATH="$work/fake" QT_QPA_PLATFORM=offscreen -- "$work/riasmc-tuner" devices)
grep -qw fake <<<"$plain" || fail "without capabilities the fake plugin in RIASMC_PLUGIN_PATH was not listed: $plain"
as_nobody "${qt_env[@]}" -- "$work/riasmc-tuner" devices >/dev/null
[ -e "$marker" ] || fail "without capabilities the planted platform plugin was not loaded (the test cannot fail)"
rm -f "$marker"

setcap cap_net_raw+ep "$work/riasmc-tuner" 2>/dev/null || { echo "SKIP: this file system refuses file capabilities"; exit 77; }
getcap "$work/riasmc-tuner" 2>/dev/null | grep -q cap_net_raw || { echo "SKIP: capability not kept"; exit 77; }

# 1. RIASMC_PLUGIN_PATH.
secure=$(as_nobody RIASMC_PLUGIN_PATH="$work/fake" QT_QPA_PLATFORM=offscreen -- "$work/riasmc-tuner" devices)
grep -qw fake <<<"$secure" && fail "with cap_net_raw+ep the fake plugin from RIASMC_PLUGIN_PATH was loaded: $secure"
# 2. Qt's own variables.
out=$(as_nobody "${qt_env[@]}" -- "$work/riasmc-tuner" devices) || fail "devices with the Qt variables set: $out"
[ -e "$marker" ] && fail "with cap_net_raw+ep the platform plugin from QT_PLUGIN_PATH was loaded"
# A run (the simulated plant from the trusted folder beside the executable) with a plot.
cp -a "$work/riasmc-tuner" "$trusted/riasmc-tuner"
setcap cap_net_raw+ep "$trusted/riasmc-tuner"
mkdir "$trusted/plugins" && chmod 755 "$trusted/plugins"
cp "$bin/plugins/riasmc_device_sim.so" "$trusted/plugins/" && chmod 644 "$trusted/plugins/riasmc_device_sim.so"
out=$(cd "$work/out" && as_nobody "${qt_env[@]}" -- "$trusted/riasmc-tuner" run --set scenario.steps=50 \
      --plot "$work/out/run.png") || fail "run --plot with the Qt variables set: $out"
[ -e "$marker" ] && fail "with cap_net_raw+ep run --plot loaded the platform plugin from QT_PLUGIN_PATH"
[ -s "$work/out/run.png" ] || fail "run --plot wrote no plot: $out"

# 3. Plugin files in the trusted folder.
try_file() { # MODE OWNER WHAT: install the fake plugin so, list the backends
  rm -f "$trusted/plugins/"*
  case $1 in
    link) ln -s "$work/fake/$(ls "$work/fake" | head -1)" "$trusted/plugins/fake.so" ;;
    *) cp "$work/fake/"*.so "$trusted/plugins/fake.so"; chmod "$1" "$trusted/plugins/fake.so"
       chown "$2" "$trusted/plugins/fake.so" ;;
  esac
  as_nobody QT_QPA_PLATFORM=offscreen -- "$trusted/riasmc-tuner" devices
}
out=$(try_file 644 0) ; grep -qw '^fake' <<<"$out" || fail "a root-owned 0644 plugin in the trusted folder was not loaded: $out"
out=$(try_file 666 0) ; grep -qw '^fake' <<<"$out" && fail "a world-writable plugin file was loaded: $out"
grep -q "writable by group or others" <<<"$out" || fail "the world-writable plugin is not reported: $out"
out=$(try_file 644 65534) ; grep -qw '^fake' <<<"$out" && fail "a plugin owned by another user was loaded: $out"
grep -q "owned by uid 65534" <<<"$out" || fail "the other user's plugin is not reported: $out"
out=$(try_file link 0) ; grep -qw '^fake' <<<"$out" && fail "a symbolic link out of the trusted folder was loaded: $out"
grep -q "symbolic link out of the trusted folder" <<<"$out" || fail "the link is not reported: $out"

echo "ok: with cap_net_raw+ep: RIASMC_PLUGIN_PATH and QT_PLUGIN_PATH/QT_QPA_* ignored, plugin files checked"
exit 0
