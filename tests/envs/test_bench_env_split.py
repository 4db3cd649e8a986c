"""scripts/bench_env.py's split of the async vector env's time, on calls worked by hand."""

import pytest

from tests.conftest import script


def _bench_env():
    return script("bench_env")


def test_the_split_adds_up_to_the_vector_steps():
    split = _bench_env().lockstep_split
    # Two vector steps of two envs: env 0 takes 2 ms then 10 ms (a scan), env 1 4 ms then 2 ms.
    env_calls = [[(0.0, 0.002), (1.0, 1.010)], [(0.0, 0.004), (1.0, 1.002)]]
    vector_s = [0.005, 0.011]
    out = split(vector_s, env_calls)
    assert out["env work"] == pytest.approx(0.003 + 0.006)  # the mean env's calls
    assert out["imbalance"] == pytest.approx(0.001 + 0.004)  # the slowest over the mean
    assert out["round trips"] == pytest.approx(0.001 + 0.001)  # the vector step over the slowest
    assert out["env work"] + out["imbalance"] + out["round trips"] == pytest.approx(sum(vector_s))
    assert out["mean env call"] == pytest.approx(0.0045)


def test_a_balanced_lockstep_has_no_imbalance():
    out = _bench_env().lockstep_split([0.003] * 3, [[(0.0, 0.002)] * 3, [(5.0, 5.002)] * 3])
    assert out["imbalance"] == pytest.approx(0.0)
    assert out["round trips"] == pytest.approx(0.003)
