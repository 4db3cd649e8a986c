"""scripts/bench_radish.py's summary over seeds and its table, on rows made up by hand: the
ATE's median, 90th percentile and worst, the other figures' medians, and the floor judged on the
worst seed rather than on one draw."""

import pytest

from tests.conftest import script


@pytest.fixture(scope="module")
def bench():
    return script("bench_radish")


def _row(seed, ate, update_ms, rpe=0.05, aligned=None):
    return {
        "log": "aces", "seed": seed, "scans": 440, "updates": 423, "ate_m": ate,
        "ate_aligned_m": 0.5 * ate if aligned is None else aligned,
        "odometry_ate_m": 100.0 + seed, "rpe_translation_rmse_m": rpe, "rpe_rotation_rmse_deg": 0.4,
        "odometry_rpe_rotation_rmse_deg": 3.4,
        "update_ms_median": update_ms,
    }  # fmt: skip


def test_summary_takes_the_ate_distribution_and_the_other_medians(bench):
    rows = [_row(0, 0.10, 30.0), _row(1, 0.40, 50.0, rpe=0.07), _row(2, 0.12, 40.0), _row(3, 0.20, 90.0)]
    s = bench.summary(rows)
    assert s["seeds"] == 4
    assert s["ate_median_m"] == pytest.approx(0.16)  # (0.12 + 0.20) / 2
    # numpy's linear 90th percentile of 0.10, 0.12, 0.20, 0.40: rank 0.9 * 3 = 2.7
    assert s["ate_p90_m"] == pytest.approx(0.20 + 0.7 * 0.20)
    assert s["ate_worst_m"] == 0.40
    assert s["ate_aligned_median_m"] == pytest.approx(0.08) and s["ate_aligned_worst_m"] == 0.20
    assert s["update_ms_median"] == 45.0
    assert s["rpe_translation_rmse_m"] == pytest.approx(0.05)
    assert s["odometry_ate_m"] == 101.5


def test_the_floor_is_judged_on_the_worst_seed(bench):
    good = bench.summary([_row(0, 0.10, 30.0), _row(1, 0.14, 30.0)])
    bad = bench.summary([_row(0, 0.10, 30.0), _row(1, 0.16, 130.0)])
    worse = bench.summary([_row(0, 0.10, 30.0, aligned=0.05), _row(1, 0.30, 30.0, aligned=0.16)])
    text = bench.table([good, bad, worse], base=20.0)
    first, second, third = text.splitlines()[2:5]
    assert first.endswith("| met / met | met |")
    assert "| 0.120 / 0.136 / 0.140 | 0.060 / 0.070 |" in first
    assert "| 1.50 |" in first  # 30 ms over the baseline's 20
    # the median seed (0.13) is under the floor, the worst is not, aligned (0.08) it is; the
    # median update is 80 ms
    assert second.endswith("| NOT met / met | met |")
    assert third.endswith("| NOT met / NOT met | met |")
    # ten seeds, one bad: the 90th percentile (0.10 + 0.1 * 0.5 = 0.15) is within the floor and
    # the worst is not, so a floor judged on the percentile would pass it
    ten = bench.summary([_row(k, 0.10, 30.0) for k in range(9)] + [_row(9, 0.60, 30.0)])
    assert ten["ate_p90_m"] == pytest.approx(0.15) and ten["ate_worst_m"] == 0.60
    assert bench.table([ten], base=None).splitlines()[2].endswith("| NOT met / NOT met | met |")


def test_a_count_of_no_seeds_is_refused(bench, capsys):
    with pytest.raises(SystemExit) as stop:
        bench.main(["--seeds", "0", "--no-baseline", "--out", "unused"])
    assert stop.value.code == 2
    assert "--seeds: expected a positive count, got 0" in capsys.readouterr().err


def test_param_is_checked_before_any_log_is_mapped(bench, tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        bench.main(["--param", "sigmaa=0.05", "--out", str(tmp_path / "out"), "--no-baseline"])
    assert exc.value.code == 2
    assert "--param: unknown gmapping parameter 'sigmaa'; did you mean 'sigma'?" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_param_reaches_the_filter(bench, tmp_path, monkeypatch):
    seen = []

    class Stop(Exception):
        pass

    def fake_map_recording(recording, config, extent, seed):
        seen.append((recording.source, config.sigma, config.kernelSize, config.particles))
        raise Stop

    monkeypatch.setattr(bench, "map_recording", fake_map_recording)
    with pytest.raises(Stop):
        bench.main(["--logs", "csail", "--param", "sigma=0.05", "--param", "kernelSize=1",
                    "--particles", "12", "--no-baseline", "--out", str(tmp_path)])  # fmt: skip
    assert len(seen) == 1
    assert "csail-corrected" in seen[0][0] and seen[0][1:] == (0.05, 1, 12)
