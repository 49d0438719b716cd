#!/usr/bin/env bash
# Time and peak memory of `subsume` on the worst input of each file kind at its documented
# limit (README, "What the tool promises"). Usage: scripts/worst_inputs.sh [path/to/subsume]
# Prints one Markdown table row per input: kind, input, exit code, wall seconds, peak MB.
set -euo pipefail
S=${1:-target/release/subsume}
S=$(realpath "$S")
ROOT=$(cd "$(dirname "$0")/.." && pwd)
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
cd "$W"

measure() { # kind, description, command...
  local kind=$1 what=$2
  shift 2
  local code=0
  /usr/bin/time -f "%e %M" -o time.txt "$@" >out.txt 2>err.txt || code=$?
  read -r seconds kilobytes < <(tail -n 1 time.txt)
  printf '| %s | %s | %s | %s | %.0f |\n' "$kind" "$what" "$code" "$seconds" "$((kilobytes / 1024))"
}

echo "| kind | input | exit | wall s | peak MB |"
echo "|---|---|---|---|---|"

# Architectures: 100,000 `not`s, a 100,000-line let chain, 40 doubling lets.
{ printf 'architecture a {\n robot obelix\n behavior b {\n applicable '; for _ in $(seq 100000); do printf 'not '; done
  printf 'bump\n reward { 1 otherwise }\n }\n subsumption { b }\n}\n'; } >nots.arch
measure architecture "100,000 nots (400 KB)" "$S" check nots.arch
{ printf 'architecture a {\n robot obelix\n let n0 = bump\n'; for i in $(seq 1 99999); do printf ' let n%d = not n%d\n' "$i" $((i - 1)); done
  printf ' behavior b {\n applicable n99999\n reward { 1 otherwise }\n }\n subsumption { b }\n}\n'; } >chain.arch
measure architecture "100,000-line let chain" "$S" check chain.arch
{ printf 'architecture a {\n robot obelix\n let e0 = bump\n'; for i in $(seq 1 39); do printf ' let e%d = e%d and e%d\n' "$i" $((i - 1)) $((i - 1)); done
  printf ' behavior b {\n applicable e39\n reward { 1 otherwise }\n }\n subsumption { b }\n}\n'; } >doubling.arch
measure architecture "40 doubling lets (2^40 tests inlined)" "$S" check doubling.arch

# Worlds: 10,000 obstacles in a 1e5 in arena; an empty 999,999 in arena; the largest grid.
world_head() { printf 'name = "w"\nunits = "in"\ncoverage_cell = %s\nbox_size = 12.0\n[arena]\nwidth = %s\nheight = %s\n[start]\nposition = [30.0, 30.0]\nheading = 0.0\n' "$1" "$2" "$3"; }
{ world_head 100.0 100000.0 100000.0; for i in $(seq 0 9999); do
    printf '[[obstacles]]\ncenter = [%d.0, %d.0]\nsize = [20.0, 20.0]\n' $((200 + (i % 100) * 990)) $((200 + (i / 100) * 990)); done; } >obstacles.toml
measure world "10,000 obstacles, 1e5 in arena, 1,000 moves" "$S" run obelix3 --world obstacles.toml --trials 1 --steps 1000
world_head 1000.0 999999.0 999999.0 >empty.toml
measure world "empty 999,999 in arena, 1,000 moves" "$S" run obelix3 --world empty.toml --trials 1 --steps 1000
world_head 1.0 1000.0 1000.0 >grid.toml
measure world "1,000,000-cell coverage grid, --trace of 2,000 moves" "$S" run obelix3 --world grid.toml --trials 1 --steps 2000 --trace grid-trace.json

# Robot profiles: 11 sonar units (708,588 reachable states, the most under the 2^20 limit with
# two bins), run with dense tables; 34 reduced bits (refused).
mkdir -p robots
python3 - "$ROOT/robots/obelix.toml" <<'PY'
import sys
text = open(sys.argv[1]).read()
units = "".join("[[sonar.units]]\nmount_deg = %d.0\nfacing_deg = %d.0\n\n" % (a, a) for a in range(-150, 180, 30))
start = text.index("[[sonar.units]]")
end = text.index("# Sonar groups")
open("robots/big.toml", "w").write((text[:start] + units + text[end:]).replace('name = "obelix"', 'name = "big"', 1))
many = "".join('[[reduced_bits]]\nname = "x%d"\nclass = "other"\nbits = ["bump"]\n\n' % i for i in range(34))
open("robots/reduced.toml", "w").write(text.replace('name = "obelix"', 'name = "reduced"', 1) + "\n" + many)
PY
mkdir -p archs
sed 's/robot obelix/robot big/' "$ROOT/architectures/monolithic.arch" >archs/big.arch
cp -r robots archs/
measure profile "11 sonar units (708,588 states), dense, 1,000 moves" "$S" run archs/big.arch --world "$ROOT/worlds/original.toml" --trials 1 --steps 1000
sed 's/robot obelix/robot reduced/' "$ROOT/architectures/obelix3.arch" >archs/reduced.arch
measure profile "34 reduced bits (refused)" "$S" check archs/reduced.arch

# Table files: the largest dense tables of obelix3, loaded and run; a 256-cluster file.
"$S" run obelix3 --world original --trials 20 --steps 1000 --save-tables tables.json >/dev/null 2>&1
measure tables "obelix3 tables after 20,000 moves ($(du -h tables.json | cut -f1))" "$S" run obelix3 --world original --load-tables tables.json

# Studies and journals: the shipped M97 study at 1,000 seeds, then its journal merged.
measure study "m97, 1,000 seeds, 2 jobs" "$S" study m97 --seeds 1000 --jobs 2 --quiet --out m97-out
measure journal "m97's 1,000-seed journal ($(du -h m97-out/runs.jsonl | cut -f1)), resumed" "$S" study m97 --seeds 1000 --quiet --resume --out m97-out
