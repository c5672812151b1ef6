# Sourced by the section scripts of bench/results/ (not a section itself: it does not end in .sh).
# BIN: the release binary (bench/results.sh exports it; built here when a section runs alone).
set -euo pipefail
ROOT=${ROOT:-$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)}
cd "$ROOT"
if [ -z "${BIN:-}" ]; then
  cargo build --release -p tribospread >&2
  BIN="$ROOT/target/release/tribospread"
fi
export BIN ROOT
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
# `timed CMD...`: runs CMD, its stdout to $WORK/out, and sets WALL_S and CPU_S (user + system).
timed() {
  /usr/bin/time -f "%e %U %S" -o "$WORK/time" "$@" >"$WORK/out"
  read -r WALL_S u s <"$WORK/time"
  CPU_S=$(awk -v u="$u" -v s="$s" 'BEGIN {printf "%.1f", u + s}')
}
