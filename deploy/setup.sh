#!/usr/bin/env bash
# Installs the Debian 12 packages that rockdem's build and tests need. Non-interactive and
# idempotent: it asks apt only for what is missing, so a second run takes a second.
# Runs as root directly, or through sudo otherwise.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git curl
  libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev libxsimd-dev
  libsqlite3-dev sqlite3
  libcpp-httplib-dev nlohmann-json3-dev
  catch2
  # The ensemble tests start a single-node Slurm of their own (tests/slurm/); python3 reads
  # their JSON answers.
  slurm-wlm munge python3
  # The Debian package's test (tests/install/deb_package.sh) runs Debian's checker on it.
  lintian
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

# The web page (web/) and its browser test: Debian's Chromium, Node.js, and the npm packages
# pinned in web/package-lock.json (uPlot, served by rockdem at /vendor/uplot; playwright-core).
# `npm ci` only when web/node_modules is missing or the lock file changed since the last one.
# node and npm are looked up by command, not by package: a machine may carry them from
# another Debian-format package (e.g. a nodejs build that bundles npm).
web_missing=()
dpkg-query -W -f='${Status}' chromium 2>/dev/null | grep -q 'install ok installed' || web_missing+=(chromium)
command -v node >/dev/null 2>&1 || web_missing+=(nodejs)
command -v npm >/dev/null 2>&1 || web_missing+=(npm)
if [ ${#web_missing[@]} -gt 0 ]; then
  echo "setup: installing ${web_missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  "${SUDO[@]}" apt-get update -qq
  "${SUDO[@]}" apt-get install -y -qq --no-install-recommends "${web_missing[@]}" >/dev/null
fi
# `npm ci` in DIR (relative to the repository) when DIR/node_modules is missing or DIR's lock
# file changed since the last one: the only step that reaches the npm registry; the tests then
# use the installed packages offline.
npm_ci_once() {
  local dir stamp sum
  dir="$(cd "$(dirname "$0")/.." && pwd)/$1"
  stamp="$dir/node_modules/.rockdem-lock.sha256"
  sum="$(sha256sum "$dir/package-lock.json" | cut -d' ' -f1)"
  if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$sum" ]; then
    echo "setup: npm ci in $1/" >&2
    (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
    echo "$sum" > "$stamp"
  fi
}
npm_ci_once web
echo "setup: web packages present" >&2
# The generated-client test of the API description (tests/service/openapi_client/):
# openapi-typescript, openapi-fetch, TypeScript and Redocly's lint engine, pinned in its lock.
npm_ci_once tests/service/openapi_client
echo "setup: API client test packages present" >&2
