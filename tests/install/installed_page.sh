#!/usr/bin/env bash
# `cmake --install` into an empty temporary prefix, then the browser test against the installed
# `rockdem serve`: it must find its page under <prefix>/share/rockdem/web (beside its own
# executable) with no source tree, build tree or node_modules to fall back on.
#   tests/install/installed_page.sh BUILD_DIR SOURCE_DIR OUT_DIR
set -euo pipefail
build=$(cd "$1" && pwd) src=$(cd "$2" && pwd) out=$3
mkdir -p "$out"
fail() { echo "installed_page: $*" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
prefix="$tmp/prefix"
cmake --install "$build" --prefix "$prefix" >"$out/install.log" 2>&1 || { cat "$out/install.log" >&2; fail "cmake --install failed"; }

for f in bin/rockdem share/rockdem/web/index.html share/rockdem/web/style.css share/rockdem/web/js/app.js \
         share/rockdem/web/vendor/uplot/uPlot.esm.js share/rockdem/web/vendor/uplot/uPlot.min.css \
         share/doc/rockdem/README.md share/doc/rockdem/model.md share/doc/rockdem/schema.md \
         lib/systemd/system/rockdem.service; do
  [ -s "$prefix/$f" ] || fail "the install lacks $f"
done
[ -x "$prefix/bin/rockdem" ] || fail "bin/rockdem is not executable"
if find "$prefix" -name node_modules | grep -q .; then fail "the install holds a node_modules directory"; fi
grep -q "^ExecStart=$prefix/bin/rockdem serve " "$prefix/lib/systemd/system/rockdem.service" \
  || fail "the systemd unit does not start $prefix/bin/rockdem: $(grep ExecStart "$prefix/lib/systemd/system/rockdem.service")"
# The installed files are copies: none of them links back into the build or source tree.
if find "$prefix" -type l | grep -q .; then fail "the install holds symbolic links"; fi
"$prefix/bin/rockdem" --version | grep -q '^rockdem ' || fail "the installed rockdem does not print its version"

# The browser test drives the installed binary; its own helpers (playwright, the page's
# formatters for comparing) come from the source tree, the service's files do not.
env -u ROCKDEM_WEB_DIR node "$src/tests/web/browser.test.mjs" --binary "$prefix/bin/rockdem" --source "$src" \
    --out "$out" --expect-page-from "$prefix/share/rockdem/web"
