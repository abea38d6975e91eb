#!/usr/bin/env bash
# Regenerates the results table of docs/reliability.md from a fresh fuzz campaign:
#   scripts/fuzz-long.sh --markdown with the options given here (default: --seconds 300), on the
#   campaign's own corpus, and pastes its table between the generated-section markers with the date,
#   the commit, the machine and the command.
# usage: scripts/update-reliability-doc.sh [--seconds S | --hours H] [--targets a,b] [--jobs N]
set -euo pipefail
cd "$(dirname "$0")/.."
args=("$@")
[ ${#args[@]} -gt 0 ] || args=(--seconds 300)
out=$(mktemp)
trap 'rm -f "$out"' EXIT
status=0
bash scripts/fuzz-long.sh "${args[@]}" --markdown > "$out" || status=$?
if [ "$status" -gt 1 ]; then
  echo "update-reliability-doc.sh: scripts/fuzz-long.sh failed (status $status)" >&2
  exit "$status"
fi
table=$(sed -n '/^| target |/,/^$/p' "$out" | grep '^|')
[ -n "$table" ] || { echo "update-reliability-doc.sh: no table in the campaign output" >&2; exit 1; }
{
  echo "Generated $(date -u +%Y-%m-%d) on \`$(hostname)\` ($(nproc) cores, $(uname -m)) at commit $(git rev-parse --short HEAD) by \`scripts/fuzz-long.sh ${args[*]} --markdown\`. Do not edit by hand."
  echo
  echo "$table"
  echo
  echo "Total executions: $(echo "$table" | awk -F'|' 'NR > 2 { gsub(/ /, "", $4); s += $4 } END { printf "%d", s }')."
} > "$out.section"
python3 - "$out.section" <<'PY'
import sys, re
section = open(sys.argv[1]).read().rstrip("\n")
p = "docs/reliability.md"
s = open(p).read()
begin, end = "<!-- BEGIN GENERATED fuzz-results -->", "<!-- END GENERATED fuzz-results -->"
i, j = s.index(begin) + len(begin), s.index(end)
open(p, "w").write(s[:i] + "\n" + section + "\n" + s[j:])
PY
rm -f "$out.section"
echo "docs/reliability.md updated; campaign exit status $status (1 = a finding, see out/fuzz-findings/)"
exit "$status"
