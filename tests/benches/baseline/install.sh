#!/usr/bin/env bash
# Installs the Python baseline (SymPy, SciPy, NumPy) into tests/benches/baseline/.venv.
set -euo pipefail
cd "$(dirname "$0")"
python3 -m venv .venv
.venv/bin/pip install --quiet --upgrade pip
.venv/bin/pip install --quiet -r requirements.txt
echo "installed: $(.venv/bin/python -c 'import sympy, scipy, numpy; print("sympy", sympy.__version__, "scipy", scipy.__version__, "numpy", numpy.__version__)')"
