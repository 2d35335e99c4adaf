#!/usr/bin/env bash
# Installs what dpsym's build, tests and demo need on a Debian 12 machine:
# Debian packages (apt-get as root, sudo otherwise) and a Python virtual
# environment with the build and test dependencies from PyPI.
#   scripts/bootstrap.sh VENV_DIR [--fuzz]
# --fuzz (make fuzz) adds clang with libFuzzer and the sanitizer runtimes, and atheris.
set -euo pipefail
venv=${1:-.venv}
fuzz=${2:-}
here=$(cd "$(dirname "$0")" && pwd)

packages=(g++ make pkg-config cmake libopencv-dev libopencv-contrib-dev libgtest-dev)
if [ "$fuzz" = "--fuzz" ]; then
    packages+=(clang libclang-rt-14-dev)
fi
python=${PYTHON:-python3}
# Python headers and venv: Debian splits them off its python3.
if ! command -v "$python" >/dev/null || ! "$python" -c 'import venv, ensurepip' 2>/dev/null; then
    packages+=(python3 python3-venv)
fi
if ! "$python" -c 'import os, sysconfig; assert os.path.exists(os.path.join(sysconfig.get_paths()["include"], "Python.h"))' 2>/dev/null; then
    packages+=(python3-dev)
fi

missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if ((${#missing[@]})); then
    echo "bootstrap: installing Debian packages: ${missing[*]}"
    sudo=""
    [ "$(id -u)" -eq 0 ] || sudo=sudo
    export DEBIAN_FRONTEND=noninteractive
    $sudo apt-get update -qq
    $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

stamp="$venv/.dpsym-requirements"
if [ ! -x "$venv/bin/python" ]; then
    echo "bootstrap: creating virtual environment $venv"
    "$python" -m venv "$venv"
fi
if ! cmp -s "$here/requirements-dev.txt" "$stamp"; then
    echo "bootstrap: installing Python build and test dependencies into $venv"
    "$venv/bin/python" -m pip install -q --upgrade pip
    "$venv/bin/python" -m pip install -q -r "$here/requirements-dev.txt"
    cp "$here/requirements-dev.txt" "$stamp"
fi
if [ "$fuzz" = "--fuzz" ] && ! "$venv/bin/python" -c 'import atheris' 2>/dev/null; then
    echo "bootstrap: installing atheris into $venv"
    "$venv/bin/python" -m pip install -q atheris
fi
