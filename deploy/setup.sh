#!/usr/bin/env bash
# Installs the Debian 12 packages that rockdem's build and tests need. Non-interactive and
# idempotent: it asks apt only for what is missing, so a second run takes a second.
# Runs as root directly, or through sudo otherwise.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev
  libsqlite3-dev sqlite3
  libcpp-httplib-dev nlohmann-json3-dev
  catch2
)

if [ "$(id -u)" -eq 0 ]; then SUDO=(); else SUDO=(sudo); fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done

if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  "${SUDO[@]}" apt-get update -qq
  "${SUDO[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
echo "setup: system packages present" >&2
