#!/usr/bin/env bash
# The repository is self-contained: nothing in it names a path outside it, and a copy of it in
# an empty directory configures with every path of the build (compile definitions, test
# commands, data directories) inside that copy.
#   tests/repo/self_contained.sh SOURCE_DIR
set -euo pipefail
src=$(cd "$1" && pwd)
fail() { echo "self_contained: $*" >&2; exit 1; }

# The repository's files: tracked plus new ones not ignored; or every file outside build trees
# and node_modules when this is not a git checkout.
if git -C "$src" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git -C "$src" ls-files -co --exclude-standard)
else
  mapfile -t files < <(cd "$src" && find . -type f ! -path './build*' ! -path '*/node_modules/*' ! -path './.git/*' | sed 's|^\./||')
fi
[ ${#files[@]} -gt 50 ] || fail "only ${#files[@]} files found in $src"

# 1. No text names a place outside the repository: the parent directory, the team's reading
# material, or the specification files that only exist there (the model and the interfaces
# are docs/model.md). The patterns are assembled so that this script does not match itself.
up='\.\.'
patterns=(
  "${up}/shared"                       # a sibling directory
  "SOURCE_DIR}/${up}"                  # CMake paths above the source tree
  "/work/"                             # the development machine's layout
  "shared/(physics|contract|style|peer-samples|seed)"
  "(^|[^/_a-z])physics\\.md"          # the specification outside the repository
  "(^|[^/_a-z])contract\\.md"
)
self="tests/repo/self_contained.sh"
args=()
for p in "${patterns[@]}"; do args+=(-e "$p"); done
existing=()
for f in "${files[@]}"; do [ "$f" != "$self" ] && [ -f "$src/$f" ] && existing+=("$f"); done
found=0
if (cd "$src" && grep -I -n -E "${args[@]}" -- "${existing[@]}") >&2; then found=1; fi
[ $found -eq 0 ] || fail "the lines above point outside the repository"

# 2. A copy with nothing beside it configures, and every absolute path the build uses is inside
# the copy (a data directory reached through <source>/.. would show up here).
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
clone="$tmp/repo"
mkdir -p "$clone"
(cd "$src" && printf '%s\0' "${files[@]}" | xargs -0 cp --parents -t "$clone" 2>/dev/null) || true
[ -f "$clone/CMakeLists.txt" ] || fail "the copy has no CMakeLists.txt"
cmake -S "$clone" -B "$clone/build" -DROCKDEM_BUILD_TESTS=ON >"$tmp/configure.log" 2>&1 \
  || { cat "$tmp/configure.log" >&2; fail "a copy of the repository alone does not configure"; }
outside=$(grep -rhoE "$tmp/[^\\\" ;)'<>]*" "$clone/build" --include='*.make' --include='*.cmake' \
            --include='Makefile' --include='*.txt' 2>/dev/null \
          | sort -u | while read -r p; do
              n=$(realpath -m "$p")
              case "$n" in "$clone"|"$clone"/*) ;; *) echo "$p";; esac
            done)
[ -z "$outside" ] || fail "the build of the copy uses paths outside it: $outside"
# The peer-sample tests read tests/data of the copy, and the copy holds the sample.
grep -rq "ROCKDEM_TEST_DATA_DIR=\\\\\"$clone/tests/data\\\\\"\|ROCKDEM_TEST_DATA_DIR=\"$clone/tests/data\"" "$clone/build/tests" \
  || grep -rq "$clone/tests/data" "$clone/build/tests" || fail "the tests' data directory is not the copy's tests/data"
[ -s "$clone/tests/data/sample_2000.txt" ] && [ -s "$clone/tests/data/bonds_2000.txt" ] || fail "tests/data lacks the N = 2000 sample"
echo "self_contained: ${#files[@]} files checked; a copy alone configures with every path inside it"
