#!/usr/bin/env bash
# Regenerates the data files of the bad-input catalogue (tests/bad_inputs/):
# the small slope terrain shared by the terrain cases (common/), and every
# damaged raster, grid, polygon and mesh of the cases that need one. The
# output is checked in; run this only to change it (needs python3 and the
# GDAL command-line tools, gdal_translate, of scripts/install-deps.sh).
#   bash tests/bad_inputs/make_inputs.sh
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
source_dir="$(cd "$here/../.." && pwd)"
cd "$here"
mkdir -p common

# The slope of tests/support/slope_rasters.hpp (48 x 24 cells of 5 m in
# UTM 33N, z = 0.3 (240 m - x), a detachment up to 8 m deep in columns 4-11,
# rows 8-15), and variants of it, as ESRI ASCII grids with a .prj each.
python3 - <<'EOF'
import math
prj = ('PROJCS["WGS_1984_UTM_Zone_33N",GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",'
       'SPHEROID["WGS_1984",6378137.0,298.257223563]],PRIMEM["Greenwich",0.0],'
       'UNIT["Degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],'
       'PARAMETER["False_Easting",500000.0],PARAMETER["False_Northing",0.0],'
       'PARAMETER["Central_Meridian",15.0],PARAMETER["Scale_Factor",0.9996],'
       'PARAMETER["Latitude_Of_Origin",0.0],UNIT["Meter",1.0]]')
site_grid = 'LOCAL_CS["quarry site grid",UNIT["metre",1],AXIS["Easting",EAST],AXIS["Northing",NORTH]]'
columns, rows, cell, west, south = 48, 24, 5.0, 500000.0, 6000000.0

def grid(path, height, crs=prj):
    lines = [f"ncols {columns}", f"nrows {rows}", f"xllcorner {west:.0f}", f"yllcorner {south:.0f}",
             f"cellsize {cell:g}", "NODATA_value -9999"]
    for row in range(rows):
        values = []
        for column in range(columns):
            z = height(row, column)
            values.append("-9999" if z is None else f"{z:.6g}")
        lines.append(" ".join(values))
    with open(path + ".asc", "w") as stream:
        stream.write("\n".join(lines) + "\n")
    if crs:
        with open(path + ".prj", "w") as stream:
            stream.write(crs)

def terrain(row, column):
    return 0.3 * (columns * cell - (column + 0.5) * cell)

def in_block(row, column):
    return 4 <= column < 12 and 8 <= row < 16

def detachment(row, column):
    return terrain(row, column) - ((12.0 - column) if in_block(row, column) else 0.0)

grid("common/terrain", terrain)
grid("common/detachment", detachment)
# A terrain without its .prj: no CRS.
grid("raster_without_crs/terrain_no_crs", terrain, crs=None)
# A detachment in an engineering (site) CRS: no transformation to UTM 33N.
grid("crs_not_transformable/detachment_site_grid", detachment, crs=site_grid)
# A 3 x 2 block of nodata cells (columns 30-32, rows 4-5) in the terrain.
grid("nodata_holes/terrain_holes", lambda r, c: None if 30 <= c < 33 and 4 <= r < 6 else terrain(r, c))
# The detachment 2 m above the terrain over the 2 x 2 cells of columns 6-7, rows 10-11 of the block.
grid("detachment_above_terrain/detachment_bulging",
     lambda r, c: terrain(r, c) + 2.0 if 6 <= c < 8 and 10 <= r < 12 else detachment(r, c))
# The detachment equal to the terrain everywhere: no cell is released.
grid("empty_release_area/detachment_flush", terrain)

def polygon(path, rings):
    features = ",".join('{"type":"Feature","properties":{},"geometry":{"type":"Polygon","coordinates":[%s]}}'
                        % ",".join("[" + ",".join(f"[{x:.1f},{y:.1f}]" for x, y in ring) + "]" for ring in [ring])
                        for ring in rings)
    with open(path, "w") as stream:
        stream.write('{"type":"FeatureCollection","crs":{"type":"name","properties":{"name":"urn:ogc:def:crs:EPSG::32633"}},'
                     '"features":[' + features + ']}\n')

# A release polygon 100 km east of the raster.
polygon("release_polygon_outside/release_far.geojson",
        [[(600020.0, 6000040.0), (600060.0, 6000040.0), (600060.0, 6000080.0), (600020.0, 6000080.0), (600020.0, 6000040.0)]])
# A rectangle over the release block (x 500020 to 500060 m, y 6000040 to 6000080 m).
polygon("detachment_above_terrain/release_block.geojson",
        [[(500020.0, 6000040.0), (500060.0, 6000040.0), (500060.0, 6000080.0), (500020.0, 6000080.0), (500020.0, 6000040.0)]])
# A bow tie over the release block: its edges cross at (500040, 6000060).
polygon("release_polygon_self_intersecting/release_bow_tie.geojson",
        [[(500020.0, 6000040.0), (500060.0, 6000080.0), (500060.0, 6000040.0), (500020.0, 6000080.0), (500020.0, 6000040.0)]])
EOF

# GeoTIFFs cut from the Olinda DTM of tests/data (UTM 25S, 90 m cells): a
# valid 16 x 16 window, the same cut to half its bytes (inside the cell
# data), and one whose bytes after the 8-byte TIFF header are overwritten.
gdal_translate -q -srcwin 0 0 16 16 "$source_dir/tests/data/olinda_dem_utm25s.tif" common/olinda_window.tif
rm -f common/olinda_window.tif.aux.xml
size=$(stat -c %s common/olinda_window.tif)
head -c $((size / 2)) common/olinda_window.tif > truncated_geotiff/olinda_truncated.tif
python3 - "$size" <<'EOF'
import sys
data = bytearray(open("common/olinda_window.tif", "rb").read())
for index in range(8, len(data)):
    data[index] = (index * 151 + 7) % 256  # deterministic garbage
open("corrupt_geotiff/olinda_corrupt.tif", "wb").write(data)
EOF

# Meshes: an OFF wall with two degenerate triangles (a repeated corner, three
# collinear corners), and a binary STL cut inside its first triangle.
cat > mesh_degenerate_triangles/ramp_degenerate.off <<'EOF'
OFF
5 3 0
0 0 0
1 0 0
1 1 0
0 1 0
2 0 0
3 0 1 2
3 0 1 1
3 0 1 4
EOF
python3 - <<'EOF'
import struct
header = b"talus bad-input catalogue: truncated binary STL".ljust(80, b" ")
triangle = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0)
data = header + struct.pack("<I", 2) + triangle + triangle
open("mesh_truncated_stl/ramp_truncated.stl", "wb").write(data[:84 + 50 + 20])
EOF
echo "bad-input data files written under $here"
