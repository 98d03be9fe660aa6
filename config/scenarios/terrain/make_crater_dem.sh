#!/usr/bin/env bash
# Generates crater_dem.tif, the small DEM of the crater_dem scenario: nothing is downloaded.
# A 16 m x 12 m patch of Mars-like ground at 0.25 m per pixel (64 x 48, Float32 elevations in
# metres) in a HiRISE-style equirectangular CRS on the Mars sphere (metres), with a regional tilt
# of 1.1 degrees, a bowl-shaped crater 0.7 m deep in the middle, two broad mounds, and a
# corner with no data (as DTMs have where stereo matching failed). Deterministic: the same
# bytes every run with the same GDAL.
#
#   config/scenarios/terrain/make_crater_dem.sh [OUT.tif]   (default: next to this script)
# Needs gdal_translate (Debian: gdal-bin).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out=${1:-$here/crater_dem.tif}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

awk -v nx=64 -v ny=48 -v cs=0.25 'BEGIN {
  printf "ncols %d\nnrows %d\nxllcorner 1000000.0\nyllcorner -250000.0\ncellsize %.2f\n", nx, ny, cs
  printf "NODATA_value -32767\n"
  for (r = 0; r < ny; r++) {                 # the first row is the northern one
    v = (ny - 1 - r + 0.5) * cs               # metres from the southern edge
    line = ""
    for (c = 0; c < nx; c++) {
      u = (c + 0.5) * cs                      # metres from the western edge
      if (u > 13.5 && v < 2.5) {              # no data in the south-east corner
        z = -32767
      } else {
        z = 120.0 + 0.02 * u                                   # tilt, rising to the east
        d2 = (u - 8.0) ^ 2 + (v - 6.0) ^ 2
        z -= 0.7 * exp(-d2 / 4.0)                              # crater: depth 0.7 m, s = 2 m
        z += 0.35 * exp(-((u - 4.0) ^ 2 + (v - 10.5) ^ 2))     # mound, 0.35 m
        z += 0.35 * exp(-((u - 12.5) ^ 2 + (v - 10.0) ^ 2))    # mound, 0.35 m
        z = sprintf("%.4f", z)
      }
      line = line (c ? " " : "") z
    }
    print line
  }
}' > "$tmp/crater_dem.asc"

gdal_translate -q -of GTiff -ot Float32 \
  -a_srs "+proj=eqc +lat_ts=0 +lat_0=0 +lon_0=0 +x_0=0 +y_0=0 +R=3396190 +units=m +no_defs" \
  -co COMPRESS=DEFLATE "$tmp/crater_dem.asc" "$tmp/crater_dem.tif"
mv "$tmp/crater_dem.tif" "$out"
echo "wrote $out"
