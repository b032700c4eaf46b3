#!/usr/bin/env bash
# The peer that the issue's throughput targets are ratios to, built the way
# RESULTS "Issue 8, session 15" describes, so that anyone can rebuild it:
# LIGGGHTS-PUBLIC 3.8.0 from Debian's source package (its orig tarball, the
# upstream source), upstream's CMake, at the flags Talus is built with
# (-O3 -march=x86-64-v2) plus upstream's own -funroll-loops -fstrict-aliasing,
# on Open MPI. This build runs the slope about 1.1 times as fast as Debian's
# binary package (built at -O2), so it is the stronger peer.
#
# Three changes to the source, none to its physics:
# - utils.h: `int_to_string` binds a temporary ostringstream to a non-const
#   reference, which GCC 12 refuses; it is rewritten with a named stream;
# - finish.cpp: a pointer compared with `> 0` (an error in GCC 12) is compared
#   with `!= 0`, which is what it means;
# - the dump styles that need VTK (not installed) are left out; the benchmark
#   decks dump nothing.
#
# Usage: bench/tools/build-liggghts.sh [DIR]   (DIR defaults to /tmp/liggghts)
# Prints the binary's path last; run the side-by-side benchmark with
#   LIGGGHTS=DIR/build/liggghts bench/liggghts_side_by_side.sh build 2
# The source is fetched with apt-get source, from deb-src entries derived from
# the deb entries already configured (a private apt state under DIR: the
# system's apt configuration is not changed).
set -euo pipefail
dir=${1:-/tmp/liggghts}
mkdir -p "$dir/apt/parts" "$dir/apt/lists/partial"
apt-get install -y -q libopenmpi-dev openmpi-bin cmake > "$dir/apt-install.log" 2>&1 ||
  { echo "build-liggghts: apt-get install failed; see $dir/apt-install.log" >&2; exit 1; }

# deb-src entries from the configured deb822 sources (and one-line lists).
for sources in /etc/apt/sources.list.d/*.sources; do
  [[ -f "$sources" ]] && sed 's/^Types: *deb$/Types: deb-src/' "$sources" > "$dir/apt/parts/$(basename "$sources")"
done
if [[ -f /etc/apt/sources.list ]]; then
  sed -n 's/^deb /deb-src /p' /etc/apt/sources.list > "$dir/apt/parts/from-sources-list.list"
fi
apt_options=(-o Dir::Etc::SourceParts="$dir/apt/parts" -o Dir::Etc::SourceList=/dev/null
             -o Dir::State::Lists="$dir/apt/lists")
apt-get "${apt_options[@]}" update > "$dir/apt-update.log" 2>&1 ||
  { echo "build-liggghts: apt-get update of the source lists failed; see $dir/apt-update.log" >&2; exit 1; }
# Only the orig tarball is needed; Debian's patches are not applied.
(cd "$dir" && apt-get "${apt_options[@]}" source --download-only liggghts > "$dir/apt-source.log" 2>&1 || true)
tarball=$(ls "$dir"/liggghts_*.orig.tar.* 2> /dev/null | head -1)
[[ -n "$tarball" ]] || { echo "build-liggghts: no orig tarball fetched; see $dir/apt-source.log" >&2; exit 1; }

rm -rf "$dir/source" && mkdir -p "$dir/source"
tar -xf "$tarball" -C "$dir/source" --strip-components=1
src="$dir/source/src"
sed -i 's|return static_cast< std::ostringstream & >(( std::ostringstream() << std::dec << a ) ).str();|std::ostringstream text; text << std::dec << a; return text.str();|' "$src/utils.h"
grep -q 'std::ostringstream text; text << std::dec << a;' "$src/utils.h" ||
  { echo "build-liggghts: utils.h did not take the int_to_string fix" >&2; exit 1; }
sed -i 's|if (neighbor->lists\[m\]->numneigh > 0)|if (neighbor->lists[m]->numneigh != 0)|' "$src/finish.cpp"
grep -q 'numneigh != 0' "$src/finish.cpp" || { echo "build-liggghts: finish.cpp did not take its fix" >&2; exit 1; }
# The VTK dumps: every source that includes a vtk header, with its header.
for file in $(grep -l '#include *[<"]vtk' "$src"/*.cpp); do
  rm -f "$file" "${file%.cpp}.h"
done

cmake -S "$src" -B "$dir/build" -DCMAKE_BUILD_TYPE=None \
  -DCMAKE_CXX_FLAGS="-O3 -march=x86-64-v2 -funroll-loops -fstrict-aliasing -std=c++11 -Wno-literal-suffix -fPIC" \
  > "$dir/cmake.log" 2>&1 || { echo "build-liggghts: cmake failed; see $dir/cmake.log" >&2; exit 1; }
cmake --build "$dir/build" --target liggghts_bin -j"$(nproc)" > "$dir/build.log" 2>&1 ||
  { echo "build-liggghts: the build failed; the end of $dir/build.log:" >&2; tail -20 "$dir/build.log" >&2; exit 1; }
echo "$dir/build/liggghts"
