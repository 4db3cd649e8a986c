"""scripts/bench_localization.py refuses a bad filter setting in one line before any world is mapped."""

import pytest

from tests.conftest import script


@pytest.mark.parametrize(
    "args, message",
    [
        (
            ["--param", "particle_map=hit"],
            "--param: gmapping.particle_map must be one of logodds, hits, got 'hit'",
        ),
        (["--param", "sigmaa=1"], "--param: unknown gmapping parameter 'sigmaa'; did you mean 'sigma'?"),
        (["--param", "sigma"], "argument --param: expected NAME=VALUE, got 'sigma'"),
    ],
)
def test_a_bad_param_is_one_line_and_exit_2(args, message, capsys):
    bench = script("bench_localization")
    with pytest.raises(SystemExit) as exc:
        bench.main([*args, "--worlds", "corridor", "--seeds", "1"])
    assert exc.value.code == 2
    assert capsys.readouterr().err.strip().splitlines()[-1].endswith(message)
