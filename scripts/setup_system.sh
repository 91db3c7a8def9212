#!/usr/bin/env bash
# Debian packages that headless rendering (Mesa's software EGL) and open3d need.
# Installs only what is missing; does nothing when all are present.
set -euo pipefail
pkgs=(libegl1 libegl-mesa0 libgl1 libgles2 libusb-1.0-0 libgomp1)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "setup: installing Debian packages: ${missing[*]}"
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
