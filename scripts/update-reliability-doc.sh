#!/usr/bin/env bash
# Regenerates the results tables of docs/reliability.md from a fresh fuzz campaign:
#   scripts/fuzz-long.sh --markdown with the options given here (default: --seconds 300), on the
#   campaign's own corpus, and pastes its table between the generated-section markers with the date,
#   the commit, the machine and the command. The campaign's summary lines are appended to the
#   committed ledger docs/fuzz-campaigns.log, and the totals over every campaign in it (per target:
#   campaigns, seconds, executions, findings) replace the second generated section.
# usage: scripts/update-reliability-doc.sh [--seconds S | --hours H] [--targets a,b] [--jobs N]
#        scripts/update-reliability-doc.sh --append-log FILE
#   --append-log FILE: no campaign; the summary lines of a campaign already run with
#   scripts/fuzz-long.sh --log FILE are appended to the ledger and the totals are recomputed (the
#   results table, which shows the last campaign this script ran, is left as it is).
set -euo pipefail
cd "$(dirname "$0")/.."
args=("$@")
[ ${#args[@]} -gt 0 ] || args=(--seconds 300)
out=$(mktemp)
trap 'rm -f "$out" "$out.lines" "$out.section"' EXIT
status=0
ledger=docs/fuzz-campaigns.log
[ -f "$ledger" ] || { echo "update-reliability-doc.sh: $ledger is missing" >&2; exit 2; }
if [ "${args[0]}" = "--append-log" ]; then
  [ ${#args[@]} -eq 2 ] || { echo "update-reliability-doc.sh: --append-log takes one file and nothing else" >&2; exit 2; }
  grep -E '^[0-9]{4}-[0-9]{2}-[0-9]{2}T[^ ]+ rev=[^ ]+ .*target=[^ ]+ seconds=[0-9]+ execs=[0-9]+ .*findings=' "${args[1]}" > "$out.lines" ||
    { echo "update-reliability-doc.sh: ${args[1]} holds no summary lines of scripts/fuzz-long.sh" >&2; exit 2; }
  : > "$out.section"  # empty: the results table stays
else
  rev=$(git rev-parse --short HEAD)  # the commit the campaign builds and runs, read before it starts
  bash scripts/fuzz-long.sh "${args[@]}" --markdown --log "$out.lines" > "$out" || status=$?
  if [ "$status" -gt 1 ]; then
    echo "update-reliability-doc.sh: scripts/fuzz-long.sh failed (status $status)" >&2
    exit "$status"
  fi
  table=$(sed -n '/^| target |/,/^$/p' "$out" | grep '^|')
  [ -n "$table" ] || { echo "update-reliability-doc.sh: no table in the campaign output" >&2; exit 1; }
  {
    echo "Generated $(date -u +%Y-%m-%d) on \`$(hostname)\` ($(nproc) cores, $(uname -m)) at commit $rev by \`scripts/fuzz-long.sh ${args[*]} --markdown\`. Do not edit by hand."
    echo
    echo "$table"
    echo
    echo "Total executions: $(echo "$table" | awk -F'|' 'NR > 2 { gsub(/ /, "", $4); s += $4 } END { printf "%d", s }')."
  } > "$out.section"
  [ -s "$out.lines" ] || { echo "update-reliability-doc.sh: the campaign wrote no summary lines" >&2; exit 1; }
fi
cat "$out.lines" >> "$ledger"
python3 - "$out.section" "$ledger" <<'PY'
import re, sys
section = open(sys.argv[1]).read().rstrip("\n")
# Totals over the ledger, per target in the order of first appearance.
totals, campaigns = {}, set()
for line in open(sys.argv[2]):
    if not line.strip() or line.startswith("#"):
        continue
    f = dict(re.findall(r"(\w+)=(\S+)", line))  # findings may read "1 (no final stats)": its digits count
    campaigns.add((line.split()[0], f["rev"]))
    t = totals.setdefault(f["target"], {"runs": 0, "seconds": 0, "execs": 0, "asan": 0, "ubsan": 0, "findings": 0})
    t["runs"] += 1
    t["seconds"] += int(f["seconds"])
    t["execs"] += int(f["execs"])
    # Lines without build= predate the fuzz-ubsan preset: they are all the fuzz preset (ASan + UBSan).
    t["ubsan" if f.get("build") == "fuzz-ubsan" else "asan"] += int(f["execs"])
    t["findings"] += int(re.match(r"\d*", f["findings"]).group() or 1)
rows = ["| target | campaigns | seconds | executions | of them ASan + UBSan | of them UBSan only | findings |",
        "|---|---:|---:|---:|---:|---:|---:|"]
for name, t in totals.items():
    rows.append(f"| `{name}` | {t['runs']} | {t['seconds']} | {t['execs']} | {t['asan']} | {t['ubsan']} | {t['findings']} |")
all_execs = sum(t["execs"] for t in totals.values())
by_build = (f" ASan + UBSan (`fuzz` preset): {sum(t['asan'] for t in totals.values())}; "
            f"UBSan only (`fuzz-ubsan` preset): {sum(t['ubsan'] for t in totals.values())}.")
ledger = ("Totals over the " + str(len(campaigns)) + " campaigns of `docs/fuzz-campaigns.log` "
          "(appended to by `scripts/update-reliability-doc.sh`; CI's short runs are not counted). Do not edit by hand.\n\n"
          + "\n".join(rows) + f"\n\nExecutions over all campaigns and targets: {all_execs} ({all_execs / 1e9:.4f} × 10⁹)." + by_build)
p = "docs/reliability.md"
s = open(p).read()
for begin, end, text in (("<!-- BEGIN GENERATED fuzz-results -->", "<!-- END GENERATED fuzz-results -->", section),
                         ("<!-- BEGIN GENERATED fuzz-totals -->", "<!-- END GENERATED fuzz-totals -->", ledger)):
    if not text:
        continue  # --append-log: the results table stays
    if begin not in s or end not in s:
        sys.exit(f"update-reliability-doc.sh: {p} lacks the marker {begin}")
    i, j = s.index(begin) + len(begin), s.index(end)
    s = s[:i] + "\n" + text + "\n" + s[j:]
open(p, "w").write(s)
PY
rm -f "$out.section" "$out.lines"
echo "docs/reliability.md updated; campaign exit status $status (1 = a finding, see out/fuzz-findings/)"
exit "$status"
