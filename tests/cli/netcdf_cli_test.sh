#!/usr/bin/env bash
# End-to-end checks of gridded currents: a Copernicus-shaped file made by ncgen drives
# `auvtrack simulate`, `auvtrack field --format netcdf` writes a CF file that reads back, and a
# malformed file is a nonzero exit naming the file.
set -uo pipefail
bin="$1"
source "$(dirname "$0")/common.sh"
data="$(cd "$(dirname "$0")/../data" && pwd)"

mkdir -p "$dir/ocean"
ncgen -o "$dir/ocean/copernicus.nc" "$data/copernicus_like.cdl" || fail "ncgen"
cat >"$dir/ocean/scenario.toml" <<'TOML'
name = "copernicus"
[time]
max_decisions = 50
[auv]
starts_m = [[10.0, 10.0], [10.0, 9.0]]
[current]
source = "netcdf"
file = "copernicus.nc"
origin_lon_lat_deg = [10.00035, 43.00025]
depth_index = 1
start_time = "2024-01-01 00:30"
TOML
# Run from another folder: the file is found beside the scenario.
(cd "$dir" && "$bin" simulate --scenario ocean/scenario.toml --policy lgvf --seed 1 >"$dir/s.json") \
  || fail "simulate with a NetCDF current"
grep -q '"per_auv_success"' "$dir/s.json" || fail "simulate JSON"

# field --format netcdf: CF attributes, time axis, and the file reads back as a current.
"$bin" field --scenario "$dir/ocean/scenario.toml" --grid 11 --format netcdf --time-steps 3 \
  --time-step-s 20 --out "$dir/f.nc" || fail "field --format netcdf"
ncdump -h "$dir/f.nc" >"$dir/f.cdl" || fail "ncdump"
grep -q ':Conventions = "CF-1.8"' "$dir/f.cdl" || fail "field netcdf lacks Conventions"
grep -q 'u:standard_name = "eastward_sea_water_velocity"' "$dir/f.cdl" || fail "field netcdf u"
grep -q 'time = 3 ;' "$dir/f.cdl" || fail "field netcdf time steps"
printf 'name = "back"\n[time]\nmax_decisions = 40\n[auv]\nstarts_m = [[1.0, 1.0]]\n[current]\nsource = "netcdf"\nfile = "f.nc"\n' \
  >"$dir/back.toml"
"$bin" simulate --scenario "$dir/back.toml" --policy straight --seed 1 >/dev/null || fail "read back"
expect_error "field time steps with csv" "--format netcdf" \
  "$bin" field --grid 3 --time-steps 2 --out "$dir/bad.csv"
expect_error "field bad format" "--format" "$bin" field --grid 3 --format grib --out "$dir/bad.nc"
[ -e "$dir/bad.csv" ] || [ -e "$dir/bad.nc" ] && fail "field left a file behind after an error"

# Malformed files: nonzero exit, the message names the file and the problem.
echo "not netcdf" >"$dir/ocean/broken.nc"
sed 's/copernicus.nc/broken.nc/' "$dir/ocean/scenario.toml" >"$dir/ocean/broken.toml"
expect_error "not NetCDF" "broken.nc: cannot open as NetCDF" \
  "$bin" simulate --scenario "$dir/ocean/broken.toml" --policy straight --seed 1
sed 's/^origin_lon_lat_deg = .*/origin_lon_lat_deg = [10.0, 43.0]/' "$dir/ocean/scenario.toml" \
  >"$dir/ocean/off.toml"
expect_error "grid off the arena" "does not contain the arena" \
  "$bin" simulate --scenario "$dir/ocean/off.toml" --policy straight --seed 1

# Issue 27, defect 7: field times the reader would refuse are not written.
expect_error "field times lost in rounding" "not strictly increasing" \
  "$bin" field --grid 3 --format netcdf --time 1 --time-step-s 1e-300 --time-steps 3 \
  --out "$dir/t1.nc"
expect_error "field times beyond 2^53" "not strictly increasing" \
  "$bin" field --grid 3 --format netcdf --time 1e17 --time-step-s 1 --time-steps 3 \
  --out "$dir/t2.nc"
[ -e "$dir/t1.nc" ] || [ -e "$dir/t2.nc" ] && fail "field wrote a time axis it cannot read"

# Issue 27, defect 12: clear messages.
expect_error "subnormal time step" "--time-step-s: must be a finite number in [2.22507e-308," \
  "$bin" field --grid 3 --format netcdf --time-steps 2 --time-step-s 1e-320 --out "$dir/t3.nc"
if grep -q "1797693" "$dir/err"; then fail "the time step message prints DBL_MAX in full"; fi
expect_error "rank timeout nan" "--rank-timeout: must be a finite number in [1, 86400] s (got 'nan')" \
  "$bin" suite --tasks paper --algos lgvf --out "$dir/suite-nan" --rank-timeout nan
expect_error "suite out empty" "--out: must name a folder (got '')" \
  "$bin" suite --tasks paper --algos lgvf --out ''

# Issue 27, defects 5 and 11: a run trained on a NetCDF scenario evaluates, resumes and sweeps
# (config.toml keeps the absolute path and the file's checksum), and an edited seed is refused
# on resume.
if have_torch "$bin"; then
  write_tiny_train_config "$dir/train.toml"
  printf 'algorithm = "mappo"\nrollout_steps = 30\nminibatches = 2\nppo_epochs = 2\n' \
    >>"$dir/train.toml"
  "$bin" train --config "$dir/train.toml" --scenario "$dir/ocean/scenario.toml" \
    --total-steps 200 --seed 2 --out "$dir/run" >/dev/null 2>&1 || fail "train on a NetCDF scenario"
  grep -q '^file_checksum = "crc32:' "$dir/run/config.toml" || fail "config.toml lacks the checksum"
  grep -q "^file = \"$dir/ocean/copernicus.nc\"" "$dir/run/config.toml" \
    || fail "config.toml lacks the absolute path"
  (cd / && "$bin" eval --run "$dir/run" --episodes 2 >"$dir/e.json") \
    || fail "eval --run of a NetCDF run: $(cat "$dir/e.json")"
  "$bin" train --resume "$dir/run" --total-steps 400 >/dev/null 2>&1 \
    || fail "train --resume of a NetCDF run"
  cp -r "$dir/run" "$dir/run-seed"
  sed -i 's/^seed = 2$/seed = 3/' "$dir/run-seed/config.toml"
  grep -q '^seed = 3$' "$dir/run-seed/config.toml" || fail "seed edit"
  expect_error "edited seed on resume" "other values of seed than the run's config.toml" \
    "$bin" train --resume "$dir/run-seed" --total-steps 600
  grep -q '^seed = 3$' "$dir/run-seed/config.toml" || fail "a refused resume rewrote config.toml"
  "$bin" sweep --config "$dir/train.toml" --tasks "$dir/ocean/scenario.toml" --eval-episodes 2 \
    --total-steps 90 --plain-progress --grid 'ppo_lr=1e-3' --out "$dir/sweep" >/dev/null 2>&1 \
    || fail "sweep on a NetCDF task"
  # The file changed under the run: refused, naming the checksum key.
  ncgen -o "$dir/ocean/copernicus.nc" "$data/copernicus_like.cdl"
  printf '\n' >>"$dir/ocean/copernicus.nc"
  expect_error "changed file" "current.file_checksum" "$bin" eval --run "$dir/run" --episodes 1
fi

finish "netcdf cli"
