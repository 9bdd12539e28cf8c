#!/usr/bin/env bash
# The real-client suite (issue 7, docs/preview.md): installs Debian's
# headless Chromium and hp2xx (the ASA filter is ci/asa.awk, awk is in
# every Debian), then runs tests/clients.rs with UMBRA_CLIENTS=1, where a
# missing client is a failure. Run from anywhere; needs root (or sudo) for
# apt-get unless the clients are already installed.
set -euo pipefail
cd "$(dirname "$0")/.."

need=()
command -v chromium >/dev/null || need+=(chromium)
command -v hp2xx >/dev/null || need+=(hp2xx)
command -v awk >/dev/null || need+=(mawk)
if [ "${#need[@]}" -gt 0 ]; then
    sudo=""
    if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
    echo "== installing ${need[*]}"
    $sudo apt-get update
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends "${need[@]}" fonts-dejavu-core
fi

echo "== clients"
chromium --version 2>/dev/null || true
dpkg-query -W -f='hp2xx ${Version}\n' hp2xx 2>/dev/null || true
UMBRA_CLIENTS=1 cargo test --test clients -- --nocapture --test-threads 2
