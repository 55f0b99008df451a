#!/usr/bin/env bash
# Set up everything GSPH needs on a fresh Debian machine, idempotently:
#   1. Debian packages (Open MPI, Eigen, voro++, ninja, ccache, python3-dev/venv)
#   2. the LAMMPS source from Debian's source package (pinned version + sha256, cached)
#   3. LAMMPS + USER-GSPH + MACHDYN + SPH + EXTRA-DUMP built into build/ (incremental)
#   4. a Python venv in .venv with the lammps module of that build, numpy, matplotlib,
#      MDAnalysis, pytest and our python/ package (editable)
# A second run only checks and rebuilds what changed.
#
# Environment:
#   LAMMPS_SOURCE_DIR  use this LAMMPS tree instead of downloading one
#   GSPH_CACHE         download cache (default ~/.cache/gsph)
#   GSPH_BUILD_DIR     build folder (default <repo>/build)
#   GSPH_VENV          venv folder (default <repo>/.venv)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
CACHE="${GSPH_CACHE:-$HOME/.cache/gsph}"
BUILD="${GSPH_BUILD_DIR:-$ROOT/build}"
VENV="${GSPH_VENV:-$ROOT/.venv}"
JOBS="${GSPH_JOBS:-$(nproc)}"
log() { printf '[setup %s] %s\n' "$(date +%H:%M:%S)" "$*"; }

# Pinned LAMMPS sources: version|orig tarball|sha256. The first that can be fetched wins.
LAMMPS_PINS=(
  "20260704+dfsg-2|lammps_20260704+dfsg.orig.tar.gz|cddbc45a047416bd48a4a0b87f24a5b61b3446982b74d18cafe619c22b17eb62"
  "20250204+dfsg.1-2|lammps_20250204+dfsg.1.orig.tar.xz|3671165bd52fad36734e0a9136c5bc5ecb225e03988f8c89aa13366a8b53b1c7"
)
DEB_PKGS=(build-essential cmake ninja-build ccache libopenmpi-dev openmpi-bin libeigen3-dev
  voro++-dev python3-dev python3-venv googletest)

# ---------------------------------------------------------------- 1. Debian packages
missing=()
for p in "${DEB_PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  log "installing Debian packages: ${missing[*]}"
  SUDO=""
  [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
fi

# ---------------------------------------------------------------- 2. LAMMPS source
fetch_lammps() {
  # A private apt configuration with deb-src entries derived from the system's own Debian
  # entry (same URIs), so no host is named here and the system's apt state is untouched.
  local apt="$CACHE/apt" uri
  mkdir -p "$apt/lists/partial" "$apt/archives/partial" "$CACHE/dl"
  uri=$(awk '/^URIs:/ {print $2; exit}' /etc/apt/sources.list.d/debian.sources 2>/dev/null || true)
  if [[ -z "$uri" ]]; then
    uri=$(awk '$1 == "deb" && $0 ~ /debian/ {for (i = 2; i <= NF; i++) if ($i ~ /:\/\//) {print $i; exit}}' \
      /etc/apt/sources.list 2>/dev/null || true)
  fi
  [[ -n "$uri" ]] || { echo "cannot find the system's Debian apt entry" >&2; return 1; }
  cat >"$apt/src.sources" <<EOF
Types: deb-src
URIs: $uri
Suites: sid trixie
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
EOF
  local opts=(-o "Dir::Etc::SourceList=$apt/src.sources" -o "Dir::Etc::SourceParts=$apt/none"
    -o "Dir::State::Lists=$apt/lists" -o "Dir::Cache=$apt" -o "APT::Sandbox::User=root")
  apt-get "${opts[@]}" update -qq >/dev/null 2>&1 || true
  local pin ver tarball sha
  for pin in "${LAMMPS_PINS[@]}"; do
    IFS='|' read -r ver tarball sha <<<"$pin"
    local dest="$CACHE/src/lammps-${ver%%+*}"
    if [[ -f "$dest/.gsph-ok" ]]; then
      echo "$dest"
      return 0
    fi
    if [[ ! -f "$CACHE/dl/$tarball" ]] || ! echo "$sha  $CACHE/dl/$tarball" | sha256sum -c --status; then
      log "downloading LAMMPS source $ver" >&2
      # the .dsc is not served, so apt exits non-zero after fetching the tarball: check by sha256
      (cd "$CACHE/dl" && apt-get "${opts[@]}" source --download-only "lammps=$ver" >/dev/null 2>&1) || true
    fi
    if [[ -f "$CACHE/dl/$tarball" ]] && echo "$sha  $CACHE/dl/$tarball" | sha256sum -c --status; then
      rm -rf "$dest.tmp" && mkdir -p "$dest.tmp"
      tar xf "$CACHE/dl/$tarball" -C "$dest.tmp" # the tarball has no top-level folder
      rm -rf "$dest" && mv "$dest.tmp" "$dest" && touch "$dest/.gsph-ok"
      echo "$dest"
      return 0
    fi
    log "LAMMPS $ver not available (or checksum mismatch), trying the next pin" >&2
  done
  echo "no pinned LAMMPS source could be fetched" >&2
  return 1
}
if [[ -z "${LAMMPS_SOURCE_DIR:-}" ]]; then
  LAMMPS_SOURCE_DIR="$(fetch_lammps)"
fi
[[ -f "$LAMMPS_SOURCE_DIR/cmake/CMakeLists.txt" ]] || {
  echo "LAMMPS_SOURCE_DIR=$LAMMPS_SOURCE_DIR is not a LAMMPS tree" >&2
  exit 1
}
log "LAMMPS source: $LAMMPS_SOURCE_DIR"

# ---------------------------------------------------------------- 3. build
export CCACHE_DIR="${CCACHE_DIR:-$CACHE/ccache}"
if [[ ! -f "$BUILD/build.ninja" ]] ||
  ! grep -q "^LAMMPS_SOURCE_DIR:PATH=$LAMMPS_SOURCE_DIR\$" "$BUILD/CMakeCache.txt" 2>/dev/null; then
  log "configuring $BUILD"
  cmake -S "$ROOT" -B "$BUILD" -G Ninja -D LAMMPS_SOURCE_DIR="$LAMMPS_SOURCE_DIR" \
    -D Python_EXECUTABLE=/usr/bin/python3 >"$BUILD.configure.log" 2>&1 ||
    { tail -40 "$BUILD.configure.log"; exit 1; }
fi
log "building (ninja -j$JOBS)"
cmake --build "$BUILD" -j "$JOBS" >"$BUILD.build.log" 2>&1 || { grep -E "error|Error" -A3 "$BUILD.build.log" | head -60; exit 1; }

# ---------------------------------------------------------------- 4. Python venv
if [[ ! -x "$VENV/bin/python" ]]; then
  log "creating venv $VENV"
  /usr/bin/python3 -m venv "$VENV"
fi
REQ="$ROOT/python/requirements.txt"
stamp="$VENV/.gsph-req-$(sha256sum "$REQ" "$ROOT/python/pyproject.toml" | sha256sum | cut -c1-16)"
if [[ ! -f "$stamp" ]]; then
  log "installing Python packages"
  "$VENV/bin/pip" install -q --disable-pip-version-check -r "$REQ"
  "$VENV/bin/pip" install -q --disable-pip-version-check --no-deps -e "$ROOT/python"
  rm -f "$VENV"/.gsph-req-* && touch "$stamp"
fi
# The lammps module of this very source tree, linked (not copied) so a rebuild is picked up.
site=$("$VENV/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
mod="$site/lammps"
rm -rf "$mod" && mkdir -p "$mod"
for f in "$LAMMPS_SOURCE_DIR"/python/lammps/*; do ln -s "$f" "$mod/"; done
ln -s "$BUILD/liblammps.so" "$mod/liblammps.so"
# where the tools find lmp, mpirun and the reference data
cat >"$VENV/gsph-env.sh" <<EOF
export GSPH_ROOT="$ROOT"
export GSPH_LMP="$BUILD/lmp"
export LAMMPS_SOURCE_DIR="$LAMMPS_SOURCE_DIR"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_rmaps_base_oversubscribe=1
EOF
"$VENV/bin/python" - <<'EOF'
from lammps import lammps
lmp = lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
assert lmp.has_style("atom", "gsph"), "atom_style gsph missing from the build"
assert "USER-GSPH" in lmp.installed_packages, lmp.installed_packages
lmp.close()
EOF
log "ready: lmp=$BUILD/lmp  venv=$VENV  (source $VENV/gsph-env.sh)"
