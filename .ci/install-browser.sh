#!/bin/sh
# Install a headless-capable Chromium for robopath's browser test (tests/test_visualization.py).
#
# Idempotent and harmless: exits 0 with a message when Chromium is already installed, when
# apt-get is not available (not Debian/Ubuntu) or when it cannot be run (not root, no sudo).
# Usage: sh .ci/install-browser.sh
set -u

for name in chromium chromium-browser; do
    if command -v "$name" >/dev/null 2>&1; then
        echo "install-browser: $(command -v "$name") is already installed: $("$name" --version 2>/dev/null || echo '?')"
        exit 0
    fi
done
if [ -x /usr/bin/chromium ]; then
    echo "install-browser: /usr/bin/chromium is already installed"
    exit 0
fi

if ! command -v apt-get >/dev/null 2>&1; then
    echo "install-browser: apt-get is not available; install Chromium with your package manager" \
         "(the browser test is skipped without it)"
    exit 0
fi

if [ "$(id -u)" -eq 0 ]; then
    SUDO=""
elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
    SUDO="sudo -n"
else
    echo "install-browser: not root and no password-less sudo; run as root:" \
         "apt-get update && apt-get install -y chromium (the browser test is skipped without it)"
    exit 0
fi

export DEBIAN_FRONTEND=noninteractive
if ! $SUDO apt-get update; then
    echo "install-browser: apt-get update failed; Chromium not installed (the browser test is skipped)"
    exit 0
fi
if ! $SUDO apt-get install -y --no-install-recommends chromium; then
    echo "install-browser: apt-get install chromium failed (the browser test is skipped)"
    exit 0
fi
echo "install-browser: installed $(command -v chromium): $(chromium --version 2>/dev/null || echo '?')"
exit 0
