#!/usr/bin/env bash
# Installs Debian's chromium, if it is missing, for the test that renders each
# FMU's documentation/index.html in a real browser
# (tests/python/test_documentation_pages.py). apt-get waits for the dpkg lock
# (another install may hold it) instead of failing, and refreshes stale
# package lists once.
set -euo pipefail

fail() {
  printf 'install_browser.sh: %s\n' "$*" >&2
  exit 1
}

command -v chromium >/dev/null && exit 0
command -v apt-get >/dev/null || fail "chromium is missing and there is no apt-get to install it"
[ "$(id -u)" = 0 ] || fail "chromium is missing; installing it needs root: apt-get install chromium"
printf 'install_browser.sh: apt-get install chromium\n' >&2
export DEBIAN_FRONTEND=noninteractive
apt_log="${TMPDIR:-/tmp}/browser_apt.log"
lock=(-o DPkg::Lock::Timeout=600)
apt_install() {
  apt-get "${lock[@]}" install -y -q --no-install-recommends chromium >"$apt_log" 2>&1
}
if ! apt_install; then
  apt-get "${lock[@]}" update -q >"$apt_log" 2>&1 || { tail -20 "$apt_log" >&2; fail "apt-get update failed"; }
  apt_install || { tail -20 "$apt_log" >&2; fail "apt-get install chromium failed"; }
fi
command -v chromium >/dev/null || fail "apt-get installed chromium, but no chromium command is on PATH"
