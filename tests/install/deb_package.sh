#!/usr/bin/env bash
# `cpack -G DEB` from the build tree, then the package inspected as a user would: its control
# fields (dpkg-deb -I) declare the Debian packages it needs, and its files (dpkg-deb -c) are the
# binary, the page with its vendored plot library, the docs and the systemd unit, under /usr.
#   tests/install/deb_package.sh BUILD_DIR OUT_DIR
set -euo pipefail
build=$(cd "$1" && pwd) out=$2
mkdir -p "$out"
fail() { echo "deb_package: $*" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
(cd "$tmp" && cpack -G DEB --config "$build/CPackConfig.cmake" -B "$tmp/pkg") >"$out/cpack.log" 2>&1 \
  || { cat "$out/cpack.log" >&2; fail "cpack -G DEB failed"; }
deb=$(find "$tmp/pkg" -maxdepth 1 -name 'rockdem_*.deb' | head -1)
[ -n "$deb" ] || fail "cpack wrote no rockdem_*.deb: $(ls "$tmp/pkg")"
dpkg-deb -I "$deb" >"$out/deb-info.txt"
dpkg-deb -c "$deb" >"$out/deb-contents.txt"
cp "$deb" "$out/"

field() { dpkg-deb -f "$deb" "$1"; }
[ "$(field Package)" = rockdem ] || fail "Package: $(field Package)"
depends=$(field Depends)
# The shared libraries the binary links, as Debian 12 names their packages, and sqlite3 for
# querying the store.
for p in libc6 libstdc++6 libgomp1 libsqlite3-0 libcpp-httplib0.11 sqlite3; do
  echo "$depends" | tr ',' '\n' | sed 's/^ *//; s/ .*//' | grep -qxF "$p" || fail "Depends lacks $p: $depends"
done
for f in ./usr/bin/rockdem ./usr/share/rockdem/web/index.html ./usr/share/rockdem/web/js/app.js \
         ./usr/share/rockdem/web/vendor/uplot/uPlot.esm.js ./usr/share/doc/rockdem/README.md \
         ./usr/share/doc/rockdem/model.md ./usr/lib/systemd/system/rockdem.service \
         ./usr/share/man/man1/rockdem.1.gz ./usr/share/doc/rockdem/changelog.gz ./usr/share/doc/rockdem/copyright; do
  grep -q " $f\$" "$out/deb-contents.txt" || fail "the package lacks $f"
done
if grep -q node_modules "$out/deb-contents.txt"; then fail "the package holds node_modules"; fi
dpkg-deb -x "$deb" "$tmp/root"
grep -q '^ExecStart=/usr/bin/rockdem serve ' "$tmp/root/usr/lib/systemd/system/rockdem.service" \
  || fail "the packaged unit does not start /usr/bin/rockdem: $(grep ExecStart "$tmp/root/usr/lib/systemd/system/rockdem.service")"
"$tmp/root/usr/bin/rockdem" --version | grep -q '^rockdem ' || fail "the packaged rockdem does not run"
# The maintainer with an address, the same in the control file and the changelog's signature.
maintainer=$(field Maintainer)
echo "$maintainer" | grep -qE '^[^<>]+ <[^<>@ ]+@[^<>@ ]+\.[a-z]+>$' || fail "Maintainer has no address: $maintainer"
zcat "$tmp/root/usr/share/doc/rockdem/changelog.gz" | grep -qF -- " -- $maintainer  " \
  || fail "the changelog is not signed by the maintainer $maintainer"
zcat "$tmp/root/usr/share/doc/rockdem/changelog.gz" | head -1 | grep -qF "rockdem ($(field Version))" \
  || fail "the changelog's first entry is not version $(field Version)"
# The manual page as man shows it: rockdem(1) with its commands.
zcat "$tmp/root/usr/share/man/man1/rockdem.1.gz" | grep -q '^\.TH ROCKDEM 1 .*rockdem '"$(field Version)" \
  || fail "the manual page is not rockdem(1) of version $(field Version)"
# Debian's package checker: no error (its warnings are explained in deploy/README.md).
if command -v lintian >/dev/null 2>&1; then
  lintian --tag-display-limit 0 "$deb" >"$out/lintian.txt" 2>&1 || true
  if grep -q '^E: ' "$out/lintian.txt"; then cat "$out/lintian.txt" >&2; fail "lintian reports errors"; fi
  echo "deb_package: lintian: $(grep -c '^E: ' "$out/lintian.txt") errors, $(grep -c '^W: ' "$out/lintian.txt") warnings"
fi
echo "deb_package: $(basename "$deb"): Depends: $depends"
