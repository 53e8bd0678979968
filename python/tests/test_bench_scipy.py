"""The scipy baseline of the plant benchmark runs at the tolerances it is given: the Rust bench
passes the FMU's own rtol and per-state atol, so the two integrate to the same accuracy
contract."""

from __future__ import annotations

import argparse

import pytest

import bench_scipy


def test_atol_vector_is_used_and_changes_the_work():
    tight = bench_scipy.bench(1e-6, [1e-3] * 4 + [1e-12] * 2 + [1e-9] * 2, stop_time=0.1)
    loose = bench_scipy.bench(1e-6, [1e3] * 4 + [1e-7] * 2 + [1e-4] * 2, stop_time=0.1)
    assert tight["atol"][4] == 1e-12 and loose["atol"][0] == 1e3
    assert tight["nfev"] > loose["nfev"], (tight["nfev"], loose["nfev"])
    # Both integrate the same trajectory, to their tolerances.
    assert abs(tight["x_p_end"] - loose["x_p_end"]) < 1e-4


@pytest.mark.parametrize("text", ["1,2,3", "1,1,1,1,1,1,1,0", "1,1,1,1,1,1,1,nan", "1,1,1,1,1,1,1,inf"])
def test_bad_atol_is_refused(text):
    with pytest.raises(argparse.ArgumentTypeError):
        bench_scipy._atol_vector(text)
