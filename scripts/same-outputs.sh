#!/usr/bin/env bash
# Run one fixed battery of glint commands with two binaries and compare every output file
# byte for byte, timing fields aside (`ns_per_sample`, `seconds`, `elapsed_s`, the ns/sample column of
# report.md, the accuracy–cost plot whose x axis is the measured time).
#
#   scripts/same-outputs.sh OLD_GLINT NEW_GLINT [WORKDIR]
#
# Exit 0 when every output is identical, 1 otherwise (the differing files are listed).
# Typical use, before and after a refactor:
#   git worktree add /tmp/old HEAD~3 && (cd /tmp/old && cargo build --release)
#   cargo build --release && scripts/same-outputs.sh /tmp/old/target/release/glint target/release/glint
set -euo pipefail
# The battery compares the datapath's outputs; the report's hardware columns (on by default
# since glint hw runs in the report) would synthesize every config: left out.
export GLINT_NO_HW=1
old=$(realpath "$1")
new=$(realpath "$2")
work=${3:-$(mktemp -d)}
repo=$(cd "$(dirname "$0")/.." && pwd)

battery() {
  local g=$1 out=$2
  mkdir -p "$out"
  cd "$out"
  "$g" report --out rep --quiet >/dev/null
  "$g" sweep --config q12 --widths 6..=12 --rounding trunc,half-even,ceil --out sw-ex --quiet >/dev/null
  "$g" sweep --config q24 --samples 200000 --seed 7 --n 16..=300 --out sw-sampled --quiet >/dev/null
  "$g" sweep --config "$repo/vectors/mixed.config.json" --samples 100000 --seed 3 --out sw-mixed --quiet >/dev/null
  for k in 0 1 2; do
    "$g" sweep --config q12 --widths 8..=12 --shard $k/3 --out shard$k --quiet >/dev/null
  done
  "$g" merge shard0 shard1 shard2 --out merged >/dev/null
  "$g" paper --out paper >/dev/null
  for s in four lobes coloured highlight1024; do
    "$g" render "$repo/examples/scenes/$s.json" --out "render-$s" --quiet >/dev/null
  done
  "$g" render "$repo/examples/scenes/highlight1024.json" --config q16 --out render-h16 --quiet >/dev/null
  for c in q8 q12 q16 q24 "$repo/vectors/mixed.config.json"; do
    "$g" vectors --config "$c" --count 16000 --seed 2024 --out vec >/dev/null
  done
  "$g" vectors --config q12 --count 5000 --seed 5 --taps --out vec-taps >/dev/null
  "$g" vectors --config q16 --count 5000 --seed 5 --format csv --out vec-csv >/dev/null
  "$g" vectors --config "$repo/vectors/mixed.config.json" --count 5000 --seed 5 --format jsonl --out vec-jsonl >/dev/null
  "$g" vectors --config q8 --exhaustive --out vec-exh >/dev/null
  "$g" check "$repo/vectors" > check.txt
  for a in "--x 0.99 --n 128" "--x-bits 0xfd71 --n 128" "--x 0.5 --n 16" "--x 1 --n 1024"; do
    # shellcheck disable=SC2086
    "$g" eval --config q16 $a --json >> eval.jsonl
    # shellcheck disable=SC2086
    "$g" eval --config q16 $a >> eval.txt
  done
  "$g" eval --config "$repo/vectors/mixed.config.json" --x 0.97 --n 300 --nl 0.5 --json >> eval.jsonl
}

normalize() {
  python3 - "$1" <<'EOF'
import json, os, re, sys
root = sys.argv[1]
def strip(o):
    if isinstance(o, dict):
        return {k: strip(v) for k, v in o.items() if k not in ("ns_per_sample", "seconds", "elapsed_s")}
    if isinstance(o, list):
        return [strip(v) for v in o]
    return o
for dp, _, fs in os.walk(root):
    for f in fs:
        p = os.path.join(dp, f)
        if f in ("accuracy_cost.svg", "report.html"):  # timings (report.html: report.md and every plot on one page)
            os.remove(p)
        elif f.endswith(".json") and os.path.getsize(p) < 200_000_000:
            try:
                o = json.load(open(p))
            except ValueError:
                continue
            json.dump(strip(o), open(p, "w"), indent=1, sort_keys=True)
        elif f.endswith(".md"):
            out, cols = [], set()
            for line in open(p):
                if line.startswith("|"):
                    cells = line.rstrip("\n").split("|")
                    if any("ns/sample" in c or "ns per" in c for c in cells):
                        cols = {i for i, c in enumerate(cells) if "ns/sample" in c or "ns per" in c}
                    elif not set(line.strip()) <= set("|-: "):
                        cells = [("~" if i in cols else c) for i, c in enumerate(cells)]
                    line = "|".join(cells) + "\n"
                else:
                    cols = set()
                out.append(re.sub(r"in [0-9.]+ s\b", "in ~ s", line))
            open(p, "w").writelines(out)
EOF
}

echo "old: $old"; (battery "$old" "$work/old")
echo "new: $new"; (battery "$new" "$work/new")
normalize "$work/old"; normalize "$work/new"
if diff -r -q "$work/old" "$work/new"; then
  echo "same outputs ($(find "$work/old" -type f | wc -l) files) in $work"
else
  echo "outputs differ (see above) in $work"
  exit 1
fi
