#!/usr/bin/env bash
# End-to-end checks of `auvtrack plot field|trajectory|curves|success` and `auvtrack render`
# through the real executable. Drawing needs gnuplot; without it only the error paths run.
set -uo pipefail
bin="$1"
source "$(dirname "$0")/common.sh"
unset AUVTRACK_GNUPLOT

have_gnuplot=1
if ! command -v gnuplot >/dev/null 2>&1; then
  have_gnuplot=0
  echo "gnuplot is not installed: checking the error paths only"
fi
is_png() { [ "$(head -c 4 "$1" | tail -c 3)" = "PNG" ]; }
is_svg() { grep -q "<svg" "$1"; }
is_gif() { [ "$(head -c 6 "$1")" = "GIF89a" ]; }

write_tiny_scenario "$dir/tiny.toml"

# Inputs of curves and success: a hand-made reproduce folder.
mkdir -p "$dir/rep/runs/masac-seed1" "$dir/rep/runs/masac-seed2" "$dir/rep/runs/mappo-seed1"
for run in masac-seed1 masac-seed2 mappo-seed1; do
  { echo "episode,return,system_success"
    for e in $(seq 1 40); do echo "$e,$((e * ${#run})),0.$((e % 10))"; done
  } >"$dir/rep/runs/$run/metrics.csv"
done
cat >"$dir/rep/report.json" <<'JSON'
{"scenario": "paper", "algorithms": [
 {"name": "masac", "per_auv_success": [{"mean": 0.6, "ci95": [0.5, 0.7], "iqm": 0.6},
   {"mean": 0.5, "ci95": [0.4, 0.6], "iqm": 0.5}, {"mean": 0.7, "ci95": [0.6, 0.8], "iqm": 0.7}],
  "system_success": {"mean": 0.88, "ci95": [0.8, 0.93], "iqm": 0.9}},
 {"name": "lgvf", "per_auv_success": [{"mean": 0.97, "ci95": [0.96, 0.98], "iqm": 0.97},
   {"mean": 0.97, "ci95": [0.96, 0.98], "iqm": 0.97}, {"mean": 0.98, "ci95": [0.97, 0.99], "iqm": 0.98}],
  "system_success": {"mean": 0.98, "ci95": [0.97, 0.99], "iqm": 0.98}}]}
JSON

# A tiny trained run, when this auvtrack has the learning code.
printf '[train]\nhidden_sizes = [8, 8]\nbatch_size = 8\nbuffer_size = 500\nwarmup_steps = 10\nthreads = 1\n' >"$dir/train.toml"
have_torch=1
if ! "$bin" train --scenario "$dir/tiny.toml" --config "$dir/train.toml" --seed 1 --out "$dir/run" \
    --episodes 1 >/dev/null 2>"$dir/train.err"; then
  have_torch=0
  grep -q "without LibTorch" "$dir/train.err" || fail "train: $(cat "$dir/train.err")"
fi
missing_run="nosuch"
[ "$have_torch" -eq 1 ] || missing_run="without LibTorch"

if [ "$have_gnuplot" -eq 1 ]; then
  mkdir -p "$dir/f"
  # field: both images, the script and its data; the script redraws them on its own.
  "$bin" plot field --scenario paper --grid 21 --out "$dir/f/fig2.png" 2>"$dir/err" || fail "plot field: $(cat "$dir/err")"
  for f in fig2.png fig2.svg fig2.gp fig2.field.dat fig2.arrows.dat fig2.vortices.dat fig2.obstacles.dat; do
    [ -s "$dir/f/$f" ] || fail "plot field lacks $f"
  done
  is_png "$dir/f/fig2.png" || fail "fig2.png is not a PNG"
  is_svg "$dir/f/fig2.svg" || fail "fig2.svg is not an SVG"
  [ "$(grep -vc '^#\|^$' "$dir/f/fig2.field.dat")" -eq 441 ] || fail "field data is not 21x21"
  rm "$dir/f/fig2.png" "$dir/f/fig2.svg"
  (cd "$dir/f" && gnuplot fig2.gp) || fail "fig2.gp does not run standalone"
  is_png "$dir/f/fig2.png" || fail "fig2.gp did not redraw fig2.png"
  "$bin" plot field --scenario strong-currents --time 50 --grid 5 --out "$dir/f/strong.png" || fail "plot field --time"

  # trajectory: from a CSV, and from one episode of a built-in policy.
  "$bin" simulate --scenario paper --policy lgvf --seed 2 --out "$dir/traj.csv" >/dev/null || fail "simulate"
  "$bin" plot trajectory --trajectory "$dir/traj.csv" --scenario paper --out "$dir/f/fig3.png" || fail "plot trajectory --trajectory"
  is_png "$dir/f/fig3.png" || fail "fig3.png is not a PNG"
  [ -s "$dir/f/fig3.paths.dat" ] || fail "plot trajectory lacks its paths"
  "$bin" plot trajectory --policy lgvf --seed 4 --out "$dir/f/lgvf.png" || fail "plot trajectory --policy"
  "$bin" eval --policy lgvf --episodes 1 --seed 4 --trajectory "$dir/eval4.csv" >/dev/null || fail "eval"
  "$bin" plot trajectory --trajectory "$dir/eval4.csv" --out "$dir/f/eval4.png" || fail "plot trajectory of eval's"
  cmp -s "$dir/f/eval4.paths.dat" "$dir/f/lgvf.paths.dat" || fail "plot trajectory --policy differs from eval --trajectory"

  # curves and success.
  "$bin" plot curves --from "$dir/rep" --out "$dir/f/fig4.png" || fail "plot curves"
  is_png "$dir/f/fig4.png" || fail "fig4.png is not a PNG"
  "$bin" plot curves --from "$dir/rep" --metric system_success --window 5 --out "$dir/f/fig4s.png" || fail "plot curves --metric"
  grep -q "moving average of 5 episodes" "$dir/f/fig4s.gp" || fail "plot curves --window"
  "$bin" plot success --report "$dir/rep/report.json" --out "$dir/f/fig5.png" || fail "plot success"
  is_png "$dir/f/fig5.png" || fail "fig5.png is not a PNG"
  is_svg "$dir/f/fig5.svg" || fail "fig5.svg is not an SVG"

  # render: an animated GIF with its script and data.
  "$bin" render --policy lgvf --scenario "$dir/tiny.toml" --frame-every 3 --out "$dir/f/r.gif" || fail "render"
  is_gif "$dir/f/r.gif" || fail "r.gif is not a GIF"
  grep -q "^frames = 11 " "$dir/f/r.gp" || fail "render: 30 decisions every 3 should make 11 frames"
  "$bin" render --trajectory "$dir/traj.csv" --frame-every 400 --out "$dir/f/paper.gif" || fail "render --trajectory"
  is_gif "$dir/f/paper.gif" || fail "paper.gif is not a GIF"
  [ "$(grep -vc '^#\|^$' "$dir/f/paper.frames.dat")" -eq 6 ] || fail "render: 1961 decisions every 400 should make 6 frames"
  if [ "$have_torch" -eq 1 ]; then
    "$bin" plot trajectory --run "$dir/run" --seed 5 --out "$dir/f/run.png" || fail "plot trajectory --run"
    is_png "$dir/f/run.png" || fail "run.png is not a PNG"
    "$bin" render --run "$dir/run" --out "$dir/f/run.gif" || fail "render --run"
    is_gif "$dir/f/run.gif" || fail "run.gif is not a GIF"
  fi
  ls -A "$dir/f" | grep -q staging && fail "a staging folder was left behind"

fi

# Errors: a message, a nonzero exit, and no output left behind.
mkdir -p "$dir/e"
expect_error "plot field bad extension" "--out must end in .png" "$bin" plot field --out "$dir/e/f.jpg"
expect_error "render bad extension" "--out must end in .gif" "$bin" render --policy lgvf --out "$dir/e/r.png"
expect_error "plot field grid" "--grid" "$bin" plot field --grid 1 --out "$dir/e/f.png"
expect_error "plot field no dir" "does not exist" "$bin" plot field --out "$dir/e/nodir/f.png"
expect_error "plot without a figure" "A subcommand is required" "$bin" plot
expect_error "trajectory two sources" "exactly one of" "$bin" plot trajectory --policy lgvf \
  --trajectory "$dir/traj.csv" --out "$dir/e/t.png"
expect_error "trajectory no source" "exactly one of" "$bin" plot trajectory --out "$dir/e/t.png"
expect_error "trajectory --run with --scenario" "own scenario" "$bin" plot trajectory --run "$dir/run" \
  --scenario paper --out "$dir/e/t.png"
expect_error "trajectory unknown policy" "policy" "$bin" plot trajectory --policy nosuch --out "$dir/e/t.png"
if [ "$have_gnuplot" -eq 1 ]; then
  expect_error "plot field unknown scenario" "paper" "$bin" plot field --scenario nosuch --out "$dir/e/f.png"
  expect_error "trajectory missing csv" "nosuch.csv" "$bin" plot trajectory --trajectory "$dir/nosuch.csv" \
    --out "$dir/e/t.png"
  expect_error "trajectory wrong scenario" "has 3 AUVs but scenario 'tiny' has 2" "$bin" plot trajectory --trajectory "$dir/traj.csv" \
    --scenario "$dir/tiny.toml" --out "$dir/e/t.png"
  expect_error "trajectory missing run" "$missing_run" "$bin" plot trajectory --run "$dir/nosuch" --out "$dir/e/t.png"
  expect_error "render missing run" "$missing_run" "$bin" render --run "$dir/nosuch" --out "$dir/e/r.gif"
  expect_error "curves missing dir" "no training runs" "$bin" plot curves --from "$dir/nosuch" --out "$dir/e/c.png"
  expect_error "curves unknown metric" "metric 'nosuch' is not a column" "$bin" plot curves --from "$dir/rep" \
    --metric nosuch --out "$dir/e/c.png"
  echo '{"algorithms": [' >"$dir/bad.json"
  expect_error "success malformed report" "invalid JSON" "$bin" plot success --report "$dir/bad.json" --out "$dir/e/s.png"
  expect_error "success missing report" "cannot read report" "$bin" plot success --report "$dir/nosuch.json" --out "$dir/e/s.png"
fi
expect_error "render negative frame-every" "--frame-every" "$bin" render --policy lgvf --frame-every -1 --out "$dir/e/r.gif"
for cmd in "plot success --report $dir/rep/report.json" "plot trajectory --policy lgvf"; do
  # shellcheck disable=SC2086
  expect_error "$cmd without gnuplot" "gnuplot-nox" env AUVTRACK_GNUPLOT=/nonexistent "$bin" $cmd --out "$dir/e/g.png"
done
expect_error "render without gnuplot" "apt-get install gnuplot-nox" \
  env AUVTRACK_GNUPLOT=/nonexistent "$bin" render --policy lgvf --out "$dir/e/g.gif"
expect_error "no gnuplot on PATH" "gnuplot not found on PATH: install the Debian package gnuplot-nox" \
  env PATH=/nonexistent "$bin" plot field --out "$dir/e/g.png"
[ -z "$(ls -A "$dir/e")" ] || fail "errors left files behind: $(ls -A "$dir/e")"

finish "plot CLI"
