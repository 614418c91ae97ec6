#!/usr/bin/env bash
# Every user-visible output of every shipped problem, into one folder, so two
# builds can be held against each other byte for byte:
#
#   examples/snapshot-outputs.sh OLD_BINARY /tmp/old
#   examples/snapshot-outputs.sh target/release/chordplan /tmp/new
#   diff -r /tmp/old /tmp/new && echo identical
#
# Extra case files (cases the shipped problems do not cover) may follow the
# folder: examples/snapshot-outputs.sh BIN OUT more/*.toml
# For each case it runs check, simulate (mechanical and kinematic, with
# --risk), simulate --cycle, plan, compare, report and circulation, keeping
# stdout, stderr, the exit code and every file written. Timings are the only
# thing that may differ between runs; they are masked (`<time>`): any
# "N s" / "N ms" in stdout and stderr, `"elapsed_s": N` in JSON and
# "solves in N s" in pages.
set -uo pipefail
bin=$(realpath "$1")
out=$2
shift 2
root=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
out=$(realpath "$out")
cases=("$root"/problems/*.toml "$@")
layouts="$out/layouts.toml"
cat > "$layouts" <<'TOML'
[[layout]]
name = "as it is"

[[layout]]
name = "one on PL"
neochordae = [{ anchor = "PMP", attach = "PL:7", length_mm = 18.0 }]

[[layout]]
name = "two"
neochordae = [{ anchor = "PMP", attach = "PL:6", length_mm = 17.0 },
              { anchor = "PMA", attach = "AL:9", length_mm = 16.0 }]
TOML

mask() { sed -E 's/[0-9]+(\.[0-9]+)? ?(ms|s|µs|us)\b/<time>/g' "$1" > "$1.m" && mv "$1.m" "$1"; }
mask_files() { # the timings inside the files a run wrote
  find "$1" -type f ! -name '*.stdout' ! -name '*.stderr' -print0 |
    xargs -0 -r sed -E -i 's/"elapsed_s": ?[-+0-9.eE]+/"elapsed_s": <time>/g; s/ solves in [0-9]+(\.[0-9]+)? s\b/ solves in <time>/g'
}

run() { # name, then the command's arguments; files go to $d
  local name=$1; shift
  (cd "$d" && "$bin" "$@" > "$d/$name.stdout" 2> "$d/$name.stderr"; echo $? > "$d/$name.rc")
  mask "$d/$name.stdout"; mask "$d/$name.stderr"
}

for c in "${cases[@]}"; do
  n=$(basename "$c" .toml)
  d="$out/$n"
  mkdir -p "$d"
  run check check "$c" --json check.json
  run simulate simulate "$c" --json simulate.json --svg simulate.svg
  run kinematic simulate "$c" --mode kinematic --json kinematic.json
  run risk simulate "$c" --risk --json risk.json
  run cycle simulate "$c" --cycle --json cycle.json --csv cycle-csv --svg cycle-svg
  run plan plan "$c" --samples 200 --seed 7 --json plan.json --svg plan.svg
  run compare compare "$c" "$layouts" --risk --json compare.json
  run report report "$c" -o report.html --samples 100 --seed 3
  run circulation circulation "$c" --json circulation.json --csv circulation-csv --svg circulation.svg
  mask_files "$d"
done
# The circulation without a case (the reference parameters) and the sweep.
d="$out/_circulation"
mkdir -p "$d"
run reference circulation --json reference.json
run sweep circulation --sweep --json sweep.json
mask_files "$d"
