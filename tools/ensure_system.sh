#!/usr/bin/env bash
# Make sure the shared libraries that the gmsh wheel and pyvista (EGL offscreen) load exist,
# the SuiteSparse headers scikit-sparse (CHOLMOD) builds against, and that python3 can create
# a venv. Installs them with apt-get when root; otherwise stops
# with a one-line message naming the packages (docs/environment.md).
set -eu
need_pkgs=()
have_lib() { ldconfig -p 2>/dev/null | grep -q "$1"; }
for pair in libGL.so.1:libgl1 libGLU.so.1:libglu1-mesa libXcursor.so.1:libxcursor1 \
            libXft.so.2:libxft2 libXinerama.so.1:libxinerama1 libgomp.so.1:libgomp1 \
            libEGL.so.1:libegl1; do
  have_lib "${pair%%:*}" || need_pkgs+=("${pair##*:}")
done
[ -f /usr/include/suitesparse/cholmod.h ] || need_pkgs+=(libsuitesparse-dev)
# optional peer of `verification bench` (PETSc TS through the system python): CFHEAT_PEERS=1
if [ "${CFHEAT_PEERS:-0}" = 1 ] && ! dpkg -s python3-petsc4py-real >/dev/null 2>&1; then
  need_pkgs+=(python3-petsc4py-real)
fi
PY=${PYTHON:-python3}
if ! command -v "$PY" >/dev/null 2>&1; then need_pkgs+=(python3); fi
if command -v "$PY" >/dev/null 2>&1 && ! "$PY" -c 'import ensurepip, venv' >/dev/null 2>&1; then
  need_pkgs+=(python3-venv)
fi
# headless Chromium to look at index.html (opt-in: WITH_BROWSER=1; no test needs it)
if [ "${WITH_BROWSER:-0}" = 1 ] && ! command -v chromium >/dev/null 2>&1; then
  need_pkgs+=(chromium)
fi
[ ${#need_pkgs[@]} -eq 0 ] && exit 0
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
  echo "installing system packages: ${need_pkgs[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${need_pkgs[@]}" >/dev/null
else
  echo "missing system packages (install as root): apt-get install -y --no-install-recommends ${need_pkgs[*]}" >&2
  exit 1
fi
