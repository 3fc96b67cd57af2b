#!/usr/bin/env bash
# One idempotent set-up step for a fresh Debian 12 machine:
#   1. Debian packages (OpenFOAM v1912, Open MPI, Eigen, parallel HDF5, yaml-cpp, Catch2, Python plotting, SciPy);
#   2. the OpenFOAM v1912 headers the adapter compiles against (from `apt-get source openfoam`);
#   3. the CMake build (engine, pd, interp, tests, the OpenFOAM adapter and the app-world libPstream).
# Re-running it when everything is in place takes seconds.
#
# Usage: ./setup.sh            set up and build
#        ./setup.sh demo       set up, build, and run the main job (a small coupled demo) into ./demo-run/
#        ./setup.sh test       set up, build, and run the whole test suite (ctest); .ci/run calls this
#        ./setup.sh --no-build set up the packages and headers only
# Environment: TFSI_DEPS (default /opt/tfsi-deps) holds the unpacked OpenFOAM headers;
#              TFSI_BUILD_DIR (default <repo>/build); TFSI_JOBS (default: nproc).
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
deps="${TFSI_DEPS:-/opt/tfsi-deps}"
build="${TFSI_BUILD_DIR:-$repo/build}"
jobs="${TFSI_JOBS:-$(nproc)}"
do_build=1
action=none
for a in "$@"; do
  case "$a" in
    --no-build) do_build=0 ;;
    demo|test) action="$a" ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) echo "setup.sh: unknown argument '$a' (allowed: demo, test, --no-build)" >&2; exit 2 ;;
  esac
done

say() { printf '[setup] %s\n' "$*"; }
sudo_if_needed() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

# ---------------------------------------------------------------- 1. packages
packages=(
  openfoam openfoam-examples libopenmpi-dev openmpi-bin libeigen3-dev libhdf5-openmpi-dev hdf5-tools libyaml-cpp-dev catch2
  cmake g++ make pkg-config dpkg-dev bzip2 xz-utils gmsh
  python3-h5py python3-matplotlib python3-numpy python3-yaml libcgal-dev python3-scipy
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# deb-src entry for the same suites, so that `apt-get source openfoam` works.
src_list=/etc/apt/sources.list.d/tfsi-debian-src.sources
need_src=0
if ! grep -rqs "deb-src" /etc/apt/sources.list /etc/apt/sources.list.d/; then need_src=1; fi
need_update=0
[ ${#missing[@]} -gt 0 ] && need_update=1
[ $need_src -eq 1 ] && [ ! -f "$deps/.openfoam-headers-ok" ] && need_update=1
if [ $need_update -eq 1 ]; then
  if [ $need_src -eq 1 ]; then
    say "adding a deb-src entry ($src_list)"
    sudo_if_needed tee "$src_list" >/dev/null <<'EOF'
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: bookworm bookworm-updates
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
EOF
  fi
  say "apt-get update"
  sudo_if_needed apt-get update -qq
fi
if [ ${#missing[@]} -gt 0 ]; then
  say "installing: ${missing[*]}"
  sudo_if_needed env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  say "packages: all present"
fi

# ---------------------------------------------------------------- 2. OpenFOAM headers
# Debian's OpenFOAM ships no headers. Unpack only what the adapter and the app-world libPstream need from
# the matching source package, then make the lnInclude link farms with OpenFOAM's own wmakeLnInclude.
of_version="$(dpkg-query -W -f='${source:Version}' openfoam)"
of_src="$deps/openfoam-src"
stamp="$deps/.openfoam-headers-ok"
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$of_version" ]; then
  say "OpenFOAM headers: present ($of_version, $of_src)"
else
  say "fetching OpenFOAM $of_version source (headers only are unpacked)"
  sudo_if_needed mkdir -p "$deps"
  tmp="$(mktemp -d "$deps/.fetch.XXXXXX")"
  trap 'rm -rf "$tmp"' EXIT
  chmod 755 "$tmp"
  (cd "$tmp" && apt-get source --download-only -qq "openfoam=$of_version" 2>&1 | grep -v -E "unsandboxed|^$" || true)
  tarball="$(ls "$tmp"/openfoam_*.orig.tar.* | head -n1)"
  top="openfoam-OpenFOAM-v${of_version%-*}"   # the top folder of the upstream tarball
  parts=(src/OpenFOAM src/OSspecific/POSIX src/finiteVolume src/meshTools src/fvOptions src/Pstream
         wmake/scripts wmake/wmakeLnInclude)
  tar -xf "$tarball" -C "$tmp" "${parts[@]/#/$top/}"
  for d in src/OpenFOAM src/OSspecific/POSIX src/finiteVolume src/meshTools src/fvOptions; do
    (cd "$tmp/$top/$d" && "$tmp/$top/wmake/wmakeLnInclude" -s . >/dev/null)
  done
  rm -rf "$of_src"
  mv "$tmp/$top" "$of_src"
  rm -rf "$tmp"; trap - EXIT
  echo "$of_version" > "$stamp"
  say "OpenFOAM headers ready in $of_src"
fi

# ---------------------------------------------------------------- 3. build
if [ $do_build -eq 1 ]; then
  say "configuring and building in $build ($jobs jobs)"
  cmake -S "$repo" -B "$build" -DCMAKE_BUILD_TYPE=Release -DTFSI_OPENFOAM_SRC="$of_src" >/dev/null
  log="$build/build.log"
  if ! cmake --build "$build" -j "$jobs" >"$log" 2>&1; then
    grep -E -B2 -A6 "error|Error" "$log" | head -80 >&2
    echo "setup.sh: build failed (full log: $log)" >&2
    exit 1
  fi
  if grep -q "warning:" "$log"; then grep -A3 "warning:" "$log" | head -40 >&2; fi
  say "build ok"
fi

# ---------------------------------------------------------------- 4. the requested action
case "$action" in
  demo)
    say "running the main job (a coarse clot embolization, benchmarks/tobin/tobin.py --demo) into $repo/demo-run"
    /usr/bin/python3 "$repo/benchmarks/tobin/tobin.py" --demo --out "$repo/demo-run"
    ;;
  test)
    say "running the test suite (ctest)"
    ctest --test-dir "$build" --output-on-failure -j "$jobs"
    ;;
esac
