#!/usr/bin/env bash
# Under file capabilities (AT_SECURE) a user's RIASMC_PLUGIN_PATH must not load code that runs
# with them. A copy of riasmc-tuner gets cap_net_raw+ep and runs as uid 65534 with the fake
# plugin's folder in RIASMC_PLUGIN_PATH: the fake backend must not be listed. The same copy
# without the capability must list it (so the test can fail).
# Usage: plugin_path_secure_test.sh BIN_DIR FAKE_PLUGIN_DIR. Exit 77 (skip) where setcap or
# setpriv are missing, or the file system or user namespace refuses capabilities.
set -u
bin=$1 fake=$2
command -v setcap >/dev/null && command -v setpriv >/dev/null || { echo "SKIP: setcap/setpriv missing"; exit 77; }
[ "$(id -u)" -eq 0 ] || { echo "SKIP: needs root to set file capabilities"; exit 77; }
work=$(mktemp -d /tmp/riasmc-secure.XXXXXX)
trap 'rm -rf "$work"' EXIT
chmod 755 "$work"
cp "$bin/riasmc-tuner" "$work/riasmc-tuner"
mkdir "$work/fake" && cp "$fake"/*.so "$work/fake/" && chmod -R a+rX "$work/fake"
run_as_nobody() {
  env -i PATH=/usr/bin:/bin HOME=/ RIASMC_PLUGIN_PATH="$work/fake" QT_QPA_PLATFORM=offscreen \
    setpriv --reuid=65534 --regid=65534 --clear-groups "$work/riasmc-tuner" devices 2>&1
}
plain=$(run_as_nobody)
if ! grep -qw fake <<<"$plain"; then
  echo "FAIL: without capabilities the fake plugin in RIASMC_PLUGIN_PATH was not listed:"; echo "$plain"; exit 1
fi
setcap cap_net_raw+ep "$work/riasmc-tuner" 2>/dev/null || { echo "SKIP: this file system refuses file capabilities"; exit 77; }
getcap "$work/riasmc-tuner" 2>/dev/null | grep -q cap_net_raw || { echo "SKIP: capability not kept"; exit 77; }
secure=$(run_as_nobody)
if grep -qw fake <<<"$secure"; then
  echo "FAIL: with cap_net_raw+ep the fake plugin from RIASMC_PLUGIN_PATH was loaded:"; echo "$secure"; exit 1
fi
echo "ok: without capabilities: fake listed; with cap_net_raw+ep: RIASMC_PLUGIN_PATH ignored"
echo "$secure"
exit 0
