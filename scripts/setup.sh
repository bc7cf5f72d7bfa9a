#!/usr/bin/env bash
# Install what ARMCHAIR needs on Debian bookworm, idempotently:
#   the Debian packages of the C build, the tests and the run scripts (and lcm-spy's: the
#   LCM Java library, a headless JDK for make types-jar, jchart2d), and the Python
#   virtual environment .venv from requirements.txt (tools: numpy, matplotlib, lcm, pytest).
#   --train also installs requirements-train.txt (PyTorch) for offline/ training.
# Quick when everything is present: it checks with dpkg and a stamp per requirements file.
set -euo pipefail
SELF=$(readlink -f "$0")
cd "$(dirname "$SELF")/.."

train=0
for a in "$@"; do
  case "$a" in
    --train) train=1 ;;
    -h|--help) sed -n '2,6p' "$SELF"; exit 0 ;;
    *) echo "setup.sh: unknown option '$a' (try --help)" >&2; exit 2 ;;
  esac
done

PKGS=(build-essential pkg-config liblcm-dev liblcm-bin libglpk-dev glpk-utils libcmocka-dev
      libsodium-dev clang clang-format libclang-rt-14-dev iproute2 util-linux parallel procps python3 python3-venv
      gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm
      liblcm-java default-jre-headless default-jdk-headless libjchart2d-java
      slurm-wlm munge openssh-server openssh-client rsync)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing Debian packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: Debian packages present"
fi

PYTHON=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv with $($PYTHON --version 2>&1)"
  "$PYTHON" -m venv .venv
fi
install_req() {
  local req=$1 stamp=.venv/.stamp-$1
  if [ ! -f "$stamp" ] || [ "$req" -nt "$stamp" ] || [ requirements.txt -nt "$stamp" ]; then
    echo "setup: pip install -r $req"
    .venv/bin/pip install -q --disable-pip-version-check -r "$req"
    touch "$stamp"
  else
    echo "setup: $req present"
  fi
}
install_req requirements.txt
[ "$train" -eq 1 ] && install_req requirements-train.txt
echo "setup: done"
