#!/usr/bin/env bash
# Create/refresh the project's Python virtual environment at <repo>/.venv.
#
# Idempotent: creates .venv with `python3 -m venv` if it is missing, installs the pinned set
# of python/requirements.txt, then the project's own package (python/pyproject.toml: the
# harness, the reference models, the study tool and its `study` console script, see
# studies/README.md) in editable mode, without build isolation (its pinned setuptools is in
# the requirements). Both run only when the requirements, pyproject.toml or the interpreter
# changed since the last successful install; a stamp file inside .venv holds the hash. Quiet
# on success, loud (non-zero exit) on any error.
#
# Usage: bash scripts/venv.sh            (PYTHON=python3.11 to pick the interpreter)
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$repo/.venv"
req="$repo/python/requirements.txt"
pyproject="$repo/python/pyproject.toml"
stamp="$venv/.requirements.sha256"
python="${PYTHON:-python3}"

die() { echo "scripts/venv.sh: ERROR: $*" >&2; exit 1; }
trap 'die "failed at line $LINENO (exit $?)"' ERR

[ -f "$req" ] || die "missing $req"
command -v "$python" >/dev/null || die "interpreter '$python' not found"

if [ ! -x "$venv/bin/python" ]; then
    rm -rf "$venv"
    "$python" -m venv "$venv" || die "'$python -m venv $venv' failed (is the venv/ensurepip module installed?)"
fi

# Hash of the requirements, the package's pyproject.toml and the venv's interpreter version.
want="$( { cat "$req" "$pyproject"; "$venv/bin/python" -c 'import sys; print(sys.version)'; } | sha256sum | cut -d' ' -f1)"
have="$(cat "$stamp" 2>/dev/null || true)"

if [ "$want" != "$have" ]; then
    rm -f "$stamp"
    if ! out="$("$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
                --no-input -r "$req" 2>&1)"; then
        echo "$out" >&2
        die "pip install -r python/requirements.txt failed"
    fi
    if ! out="$("$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
                --no-input --no-deps --no-build-isolation -e "$repo/python" 2>&1)"; then
        echo "$out" >&2
        die "pip install -e python (the servo-fmus package) failed"
    fi
    # Fail loudly if the environment is inconsistent or the key imports break.
    "$venv/bin/python" -m pip check --disable-pip-version-check >/dev/null \
        || { "$venv/bin/python" -m pip check >&2 || true; die "pip check failed"; }
    "$venv/bin/python" -c 'import fmpy, fmpy.validation, numpy, scipy, matplotlib, pytest, dask, distributed, pyarrow, tqdm, harness, servo_reference, stewart_reference, study' \
        || die "installed packages do not import"
    echo "$want" > "$stamp"
fi

[ -x "$venv/bin/study" ] || die "the study console script is missing from $venv/bin"
