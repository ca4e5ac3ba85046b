#!/usr/bin/env bash
# The Python module's tests: a virtual environment (created if missing) with maturin, pytest,
# numpy, gymnasium, pandas and pyarrow from PyPI; the module built into it by `maturin develop`
# (cargo's dev profile, so it shares `cargo build`'s artifacts: only PyO3 and the module's own
# crate compile); then app/python/tests, which compare the module's numbers with the CLI's
# (`cargo build` first: the tests run target/debug/dynasim, or $DYNASIM_BIN).
#
#   cargo build && tests/python.sh [VENV_DIR]        # default .venv
#
# .ci/run runs it after `cargo test`. Extra arguments after `--` go to pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
venv="$(realpath -m "${1:-.venv}")"
[ "$#" -gt 0 ] && shift
[ "${1:-}" = "--" ] && shift
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet --disable-pip-version-check \
  "maturin>=1.8,<2" pytest numpy "gymnasium>=1.0" pandas pyarrow
target="${CARGO_TARGET_DIR:-$PWD/target}"
export DYNASIM_BIN="${DYNASIM_BIN:-$target/debug/dynasim}"
[ -x "$DYNASIM_BIN" ] || { echo "python.sh: no CLI at $DYNASIM_BIN: run cargo build first" >&2; exit 1; }
# The module must reuse `cargo build`'s artifacts (its feature pins), not compile the tree again.
python3 tests/python_shares_build.py
(cd app/python && VIRTUAL_ENV="$venv" PATH="$venv/bin:$PATH" "$venv/bin/maturin" develop --quiet)
"$venv/bin/python" -m pytest -q -p no:cacheprovider app/python/tests "$@"
