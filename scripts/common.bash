# Shared by scripts/test, scripts/demo, scripts/fuzz and benchmark/run: install the
# Debian packages, then build the package in a catkin workspace outside the source
# tree: <repository>-workspace/ beside the repository (e.g. quadcopter_sim-workspace/
# next to quadcopter_sim/), or $QUADCOPTER_SIM_WS. Never inside the repository: rosrun
# searches the whole package directory for executables, and a build inside it would
# make `rosrun quadcopter_sim ...` ambiguous. Source it; do not run it.

# Debian's python3 has the ROS modules; a python3 earlier on PATH (pyenv, conda, a
# virtualenv) usually does not.
export PATH="/usr/bin:/bin:/usr/sbin:/sbin:${PATH}"

QS_REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# The default workspace of a mode ("" for the normal one, e.g. "sanitize"), beside
# the repository.
qs_default_ws() { printf '%s-workspace%s' "${QS_REPO}" "${1:+-$1}"; }
QS_WS="${QUADCOPTER_SIM_WS:-$(qs_default_ws)}"

qs_log() { printf '[quadcopter_sim] %s\n' "$*" >&2; }

# Installs every package of scripts/debian-packages.txt that is not installed yet.
qs_install_deps() {
  local wanted missing=()
  while read -r wanted; do
    [[ -z "${wanted}" || "${wanted}" == \#* ]] && continue
    if ! dpkg-query -W -f='${Status}' "${wanted}" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("${wanted}")
    fi
  done < "${QS_REPO}/scripts/debian-packages.txt"
  if [[ ${#missing[@]} -eq 0 ]]; then
    qs_log "all Debian packages are installed"
    return 0
  fi
  qs_log "installing: ${missing[*]}"
  local sudo=()
  if [[ "$(id -u)" != 0 ]]; then
    if ! command -v sudo > /dev/null; then
      qs_log "error: not root and no sudo; install these packages: ${missing[*]}"
      return 1
    fi
    sudo=(sudo)
  fi
  # Refresh the package lists only when a package cannot be found in them.
  if ! apt-cache show "${missing[@]}" > /dev/null 2>&1; then
    "${sudo[@]}" apt-get update -q || return 1
  fi
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}" || {
    qs_log "error: apt-get install failed"
    return 1
  }
}

# Creates (or reuses) the workspace with the repository linked into src/, and builds.
qs_build() {
  case "$(realpath -m "${QS_WS}")/" in
    "$(realpath "${QS_REPO}")"/*)
      qs_log "error: the workspace ${QS_WS} is inside the repository; choose one outside it (QUADCOPTER_SIM_WS)"
      return 1
      ;;
  esac
  mkdir -p "${QS_WS}/src" || {
    qs_log "error: cannot create the workspace ${QS_WS}; set QUADCOPTER_SIM_WS to a writable directory"
    return 1
  }
  local link="${QS_WS}/src/quadcopter_sim"
  if [[ ! -e "${link}" ]]; then
    ln -s "${QS_REPO}" "${link}"
  fi
  if [[ -d "${QS_REPO}/.workspace" || -d "${QS_REPO}/.workspace-sanitize" ]]; then
    qs_log "warning: ${QS_REPO}/.workspace*/ (the old place of these workspaces) makes" \
      "'rosrun quadcopter_sim ...' ambiguous; remove it"
  fi
  # catkin and rospack skip a directory with CATKIN_IGNORE: a workspace beside the
  # repository in someone's catkin src/ is not crawled as a second copy of the package.
  touch "${QS_WS}/CATKIN_IGNORE"
  (
    cd "${QS_WS}" &&
      catkin_make -j"$(nproc)" \
        -DCMAKE_BUILD_TYPE="${QUADCOPTER_SIM_BUILD_TYPE:-Release}" \
        -DPYTHON_EXECUTABLE=/usr/bin/python3 \
        -DCATKIN_ENABLE_TESTING=ON \
        ${QUADCOPTER_SIM_CMAKE_ARGS:-}
  )
}
