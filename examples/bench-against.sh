#!/usr/bin/env bash
# The criterion benches of this checkout against another checkout's (a
# worktree of an earlier commit, say), side by side in one run: each bench
# target runs in the other checkout, then here, in turn, so that both see
# the same state of the machine. Prints each benchmark's median in both
# and the ratio (this / other).
#
#   git worktree add --detach ../before <commit>
#   examples/bench-against.sh ../before [criterion args, e.g. --measurement-time 3]
set -euo pipefail
other=$(realpath "$1")
shift
here=$(cd "$(dirname "$0")/.." && pwd)
for b in "$here"/benches/*.rs; do
  name=$(basename "$b" .rs)
  for dir in "$other" "$here"; do
    (cd "$dir" && cargo bench --quiet --bench "$name" -- "$@" > /dev/null 2>&1)
  done
done
python3 - "$other" "$here" <<'PY'
import json, os, sys
other, here = sys.argv[1], sys.argv[2]
def medians(root):
    out = {}
    base = os.path.join(root, "target", "criterion")
    for d, _, files in os.walk(base):
        if "estimates.json" in files and os.path.basename(d) == "new":
            key = os.path.relpath(os.path.dirname(d), base)
            with open(os.path.join(d, "estimates.json")) as f:
                out[key] = json.load(f)["median"]["point_estimate"]
    return out
a, b = medians(other), medians(here)
print(f"{'benchmark':58} {'other':>12} {'this':>12} {'ratio':>7}")
for k in sorted(set(a) & set(b)):
    if k.endswith("report"):
        continue
    print(f"{k:58} {a[k]/1e3:10.2f}us {b[k]/1e3:10.2f}us {b[k]/a[k]:7.3f}")
PY
