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

finish "netcdf cli"
