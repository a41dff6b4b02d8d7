#!/usr/bin/env bash
# End-to-end checks of `auvtrack scenarios|field|simulate` through the real executable.
set -uo pipefail
bin="$1"
source "$(dirname "$0")/common.sh"

# scenarios
"$bin" scenarios >"$dir/list" || fail "scenarios exit"
for name in paper paper-literal strong-currents drifting-vortices evasive-target five-auvs obstacle-field; do
  grep -q "^$name " "$dir/list" || fail "scenarios lacks $name"
done

# the current-aware baseline on a suite task, and a copied preset file (its `base` included)
"$bin" eval --policy lgvf-current --scenario obstacle-field --episodes 2 --seed 777 >"$dir/e.json" ||
  fail "eval --policy lgvf-current"
grep -q '"system_success"' "$dir/e.json" || fail "eval lgvf-current JSON lacks system_success"
scenarios_dir="$(dirname "$0")/../../scenarios"
cp "$scenarios_dir/strong-currents.toml" "$dir/mine.toml" || fail "copy a preset file"
"$bin" simulate --scenario "$dir/mine.toml" --policy lgvf --seed 3 --out "$dir/m.csv" >"$dir/m.json" ||
  fail "simulate a copied preset file"
"$bin" simulate --scenario strong-currents --policy lgvf --seed 3 --out "$dir/p.csv" >"$dir/p.json" ||
  fail "simulate strong-currents"
cmp -s "$dir/m.csv" "$dir/p.csv" || fail "a copied preset file does not run as the preset"

# field: header, N×N rows, edges included, SI values
"$bin" field --scenario paper --grid 5 --out "$dir/f.csv" || fail "field exit"
[ "$(head -1 "$dir/f.csv")" = "x,y,u,v,speed,vorticity" ] || fail "field header"
[ "$(($(wc -l <"$dir/f.csv") - 1))" -eq 25 ] || fail "field rows"
grep -q "^-20,-20," "$dir/f.csv" || fail "field lacks corner (-20,-20)"
grep -q "^20,20," "$dir/f.csv" || fail "field lacks corner (20,20)"
"$bin" field --scenario strong-currents --grid 3 --time 100 --out "$dir/g.csv" || fail "field --time"
expect_error "field grid 1" "--grid" "$bin" field --grid 1 --out "$dir/bad.csv"
expect_error "field negative time" "--time" "$bin" field --grid 4 --time -1 --out "$dir/bad.csv"
expect_error "field no dir" "does not exist" "$bin" field --grid 4 --out "$dir/nodir/x.csv"
expect_error "field unknown scenario" "paper" "$bin" field --grid 4 --scenario nosuch --out "$dir/bad.csv"
[ -e "$dir/bad.csv" ] && fail "field left a file behind after an error"

# simulate: JSON keys and trajectory layout
"$bin" simulate --scenario paper --policy straight --seed 3 --out "$dir/t.csv" >"$dir/s.json" || fail "simulate exit"
for key in per_auv_success system_success collisions first_contact_step formation_error; do
  grep -q "\"$key\"" "$dir/s.json" || fail "simulate JSON lacks $key"
done
[ "$(head -1 "$dir/t.csv")" = "step,t,vehicle,x,y,heading" ] || fail "trajectory header"
grep -q "^0,0,target,0,0," "$dir/t.csv" || fail "trajectory lacks the target's start"
grep -q "^0,0,auv2,16,14," "$dir/t.csv" || fail "trajectory lacks auv2's start"
"$bin" simulate --scenario paper --policy random --seed 3 >"$dir/a.json" || fail "simulate random"
"$bin" simulate --scenario paper --policy random --seed 3 >"$dir/b.json" || fail "simulate random again"
cmp -s "$dir/a.json" "$dir/b.json" || fail "simulate is not deterministic"
expect_error "simulate bad policy" "policy" "$bin" simulate --policy nosuch --seed 1
expect_error "simulate missing seed" "seed" "$bin" simulate --policy random
expect_error "simulate no dir" "does not exist" "$bin" simulate --policy random --seed 1 --out "$dir/nodir/t.csv"
printf '[auv]\nstarts_m = [[1.0, 1.0]]\nspeed_mps = -1.0\n' >"$dir/bad.toml"
expect_error "simulate bad scenario" "auv.speed_mps" "$bin" simulate --scenario "$dir/bad.toml" --policy random --seed 1 --out "$dir/t2.csv"
[ -e "$dir/t2.csv" ] && fail "simulate left a trajectory behind after an error"

finish "sim CLI"
