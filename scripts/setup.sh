#!/usr/bin/env bash
# Set up sloshopt on a fresh Debian 12 machine, idempotently.
#
#   scripts/setup.sh            Python environment in .venv/ (+ OpenFOAM when the
#                               default config uses the CFD evaluator)
#   scripts/setup.sh --tests    also everything the test suite runs for real:
#                               OpenFOAM and a one-node Slurm (packages only; the
#                               tests start and stop the daemons themselves)
#
# Re-running it is cheap: what is already there is left alone.
set -euo pipefail
cd "$(dirname "$0")/.."

with_cfd=0
with_slurm=0
for arg in "$@"; do
    case "$arg" in
        --tests) with_cfd=1; with_slurm=1 ;;
        --cfd) with_cfd=1 ;;
        --slurm) with_slurm=1 ;;
        -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
        *) echo "setup.sh: unknown option '$arg' (allowed: --tests, --cfd, --slurm)" >&2; exit 2 ;;
    esac
done
if grep -Eq '^evaluator:[[:space:]]*cfd' config/config.yaml; then
    with_cfd=1
fi

python=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
    echo "setup.sh: creating .venv with $($python --version)"
    "$python" -m venv .venv
fi
# envs/requirements.txt pins the core and every extra of pyproject.toml (workflow: snakemake;
# fields: pyvista, vtk; test: pytest): the README's commands use them all.
if ! .venv/bin/python -c "import sloshopt, snakemake, snakemake_executor_plugin_slurm, pymoo, numba, sklearn, pyvista, pytest" 2>/dev/null || [ ! -x .venv/bin/ruff ] \
        || [ envs/requirements.txt -nt .venv/.installed ] || [ pyproject.toml -nt .venv/.installed ]; then
    echo "setup.sh: installing Python packages (envs/requirements.txt: the core and every extra) and sloshopt"
    .venv/bin/python -m pip install --quiet --upgrade pip
    .venv/bin/python -m pip install --quiet -r envs/requirements.txt
    .venv/bin/python -m pip install --quiet --no-deps -e .
    touch .venv/.installed
fi
echo "setup.sh: Python environment ready: .venv/bin/sloshopt, .venv/bin/snakemake"

# Debian packages: one apt-get update, only when something is missing.
apt_missing=()
want_apt() {
    local pkg
    for pkg in "$@"; do
        dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || apt_missing+=("$pkg")
    done
}
if [ "$with_cfd" = 1 ]; then
    want_apt $(grep -v '^#' envs/apt-cfd.txt)
fi
if [ "$with_slurm" = 1 ]; then
    want_apt slurmctld slurmd slurm-client munge
fi
if [ "${#apt_missing[@]}" -gt 0 ]; then
    if [ "$(id -u)" -ne 0 ]; then
        echo "setup.sh: need root to install: ${apt_missing[*]}" >&2
        echo "  run: sudo apt-get update && sudo apt-get install -y --no-install-recommends ${apt_missing[*]}" >&2
        exit 1
    fi
    echo "setup.sh: apt-get install ${apt_missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q
    apt-get install -y -q --no-install-recommends "${apt_missing[@]}"
fi
if [ "$with_cfd" = 1 ]; then
    bash scripts/install-openfoam.sh
fi
if [ "$with_slurm" = 1 ]; then
    bash scripts/slurm/install.sh
fi
echo "setup.sh: done"
