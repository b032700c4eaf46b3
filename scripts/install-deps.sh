#!/usr/bin/env bash
# Installs every Debian package Talus needs, and only those that are missing.
#
# Idempotent: a second run changes nothing and does not even call apt-get when
# everything is present. Catch2 v3 comes from the backports suite of the
# distribution already configured in apt's sources; the suite is added to that
# existing source entry (no mirror host name is ever written here).
# With --with-liggghts it also installs LIGGGHTS-PUBLIC 3.8 (Debian's liggghts
# package, with its MPI launcher), the peer bench/liggghts_side_by_side.sh runs
# beside Talus; nothing else needs it.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libgdal-dev gdal-bin libcgal-dev
  libnetcdf-dev libnetcdf-c++4-dev netcdf-bin libhdf5-dev hdf5-tools
  libtomlplusplus-dev libcli11-dev libfmt-dev libspdlog-dev nlohmann-json3-dev gnuplot-nox
  libpng-dev chromium
  clang libclang-rt-dev libomp-dev
)
backport_packages=(libcatch2-dev)
for argument in "$@"; do
  case "$argument" in
    --with-liggghts) packages+=(liggghts) ;;
    *) echo "install-deps: unknown option '$argument'; valid: --with-liggghts" >&2; exit 2 ;;
  esac
done

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
apt_get() { "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 "$@"; }

is_installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }

# shellcheck disable=SC1091
codename=$(. /etc/os-release && echo "${VERSION_CODENAME:-}")
backports="${codename}-backports"

# Adds "<codename>-backports" to the already configured Debian entry, in either
# the deb822 (*.sources) or the one-line (sources.list) format.
add_backports_suite() {
  local changed=1 file
  for file in /etc/apt/sources.list.d/*.sources; do
    [ -f "$file" ] || continue
    grep -qE "^Suites:.*\b${backports}\b" "$file" && return 0
    if grep -qE "^Suites:([[:space:]]+[^[:space:]]+)*[[:space:]]+${codename}([[:space:]]|$)" "$file" &&
       grep -qiE "^URIs:.*debian" "$file"; then
      "${sudo_cmd[@]}" sed -i -E "s/^(Suites:([[:space:]]+[^[:space:]]+)*[[:space:]]+${codename})([[:space:]]|$)/\1 ${backports}\3/" "$file"
      changed=0
      break
    fi
  done
  if [ "$changed" -ne 0 ] && [ -f /etc/apt/sources.list ]; then
    grep -qE "^deb[[:space:]].*[[:space:]]${backports}[[:space:]]" /etc/apt/sources.list && return 0
    local line
    line=$(grep -E "^deb[[:space:]]+[^[:space:]]*debian[^[:space:]]*[[:space:]]+${codename}[[:space:]]" /etc/apt/sources.list | head -n 1 || true)
    if [ -n "$line" ]; then
      echo "${line/ ${codename} / ${backports} }" | "${sudo_cmd[@]}" tee -a /etc/apt/sources.list >/dev/null
      changed=0
    fi
  fi
  if [ "$changed" -ne 0 ]; then
    echo "install-deps: found no Debian '${codename}' entry in apt's sources to add ${backports} to" >&2
    exit 1
  fi
}

missing=()
for p in "${packages[@]}"; do is_installed "$p" || missing+=("$p"); done
missing_backports=()
for p in "${backport_packages[@]}"; do is_installed "$p" || missing_backports+=("$p"); done

if [ ${#missing[@]} -eq 0 ] && [ ${#missing_backports[@]} -eq 0 ]; then
  echo "install-deps: all packages present"
  exit 0
fi

[ ${#missing_backports[@]} -gt 0 ] && add_backports_suite
apt_get update
[ ${#missing[@]} -gt 0 ] && apt_get install -y --no-install-recommends "${missing[@]}"
[ ${#missing_backports[@]} -gt 0 ] && apt_get install -y --no-install-recommends -t "${backports}" "${missing_backports[@]}"
echo "install-deps: installed ${missing[*]} ${missing_backports[*]}"
