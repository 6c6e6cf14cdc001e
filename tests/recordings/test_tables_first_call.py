"""The fast table kernel's first call does not import scipy.linalg, and numba's BLAS still works after it."""

from __future__ import annotations

import subprocess
import sys

CHILD = """
import sys
import numpy as np
from numba import njit
from gaitlab.importers.sources import Source
from gaitlab.importers.tables import read_table_fast

data = b"location,t,a\\n" + b"left_shank,1.5,2.25\\nright_shank,2.5,-3e-2\\n" * 5
out = read_table_fast(
    Source("x.csv", None, data), skip_lines=1, delimiter=",", columns=[(1, "t"), (2, "a")], n_fields=3,
    string_column=0,
)
assert out is not None
blocks, rows, groups = out
assert [g[0] for g in groups] == [b"left_shank", b"right_shank"]
assert blocks[0][:5].tolist() == [[1.5, 2.25]] * 5
print("linalg_after_kernel", "scipy.linalg" in sys.modules)

@njit(cache=False)
def dot(a, b):
    return np.dot(a, b)

x = np.arange(6.0).reshape(2, 3)
assert np.array_equal(dot(x, x.T), x @ x.T)
print("linalg_after_dot", "scipy.linalg" in sys.modules)
"""


def test_first_kernel_call_skips_scipy_linalg_and_blas_still_works() -> None:
    out = subprocess.run(
        [sys.executable, "-c", CHILD], capture_output=True, text=True, check=True, timeout=240
    )
    lines = dict(line.split() for line in out.stdout.splitlines())
    assert lines == {"linalg_after_kernel": "False", "linalg_after_dot": "True"}
