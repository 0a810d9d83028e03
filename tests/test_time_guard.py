"""The guard on time (issue 23 item 4): a batch estimated above the budget is refused before any
case is built, with the estimate and the knobs that shrink it, unless allow_long=True."""
import time

import pytest

import flexarm_lib as fl
from flexarm_lib import _checks


def test_hours_of_work_are_refused_at_once_with_the_estimate(monkeypatch):
    # 2000 cases of 100 s at delta = 0.1 ms: 2e9 case-steps; at the benchmark's 400 ns each
    # (the cost is pinned: an earlier batch of the session may have measured another)
    monkeypatch.setattr(_checks, "_SECONDS_PER_CASE_STEP", {"batch": 4e-7})
    t0 = time.perf_counter()
    with pytest.raises(fl.SizeError) as err:
        fl.run_batch("fig5", {"k": [0.3 + 1e-4 * i for i in range(2000)]}, delta=1e-4, t_final=100.0,
                     window=(90.0, 100.0))
    assert time.perf_counter() - t0 < 5.0                 # refused before building 400 cases
    msg = str(err.value)
    assert "2e+09 case-steps" in msg and "t_final" in msg and "delta" in msg and "allow_long=True" in msg
    cost = _checks.seconds_per_case_step()
    assert cost == 4e-7 and f"{2e9 * cost / 60:.3g} min" in msg    # the estimate: case-steps x cost


def test_the_budget_comes_from_the_environment(monkeypatch):
    monkeypatch.setenv("FLEXARM_TIME_LIMIT_S", "1e-6")
    with pytest.raises(fl.SizeError, match="FLEXARM_TIME_LIMIT_S"):
        fl.run_batch("fig5", {"k": [0.3, 0.45]}, t_final=0.2, window=(0.1, 0.2))
    res = fl.run_batch("fig5", {"k": [0.3, 0.45]}, t_final=0.2, window=(0.1, 0.2), allow_long=True)
    assert res.shape == (2,)
    for bad in ("soon", "0", "-5", "nan", "inf"):
        monkeypatch.setenv("FLEXARM_TIME_LIMIT_S", bad)
        with pytest.raises(fl.SizeError, match="FLEXARM_TIME_LIMIT_S must be a positive"):
            _checks.time_limit()


def test_allow_long_must_be_a_bool():
    with pytest.raises(fl.SizeError, match="allow_long must be True or False"):
        fl.run_batch("fig5", {"k": [0.3]}, t_final=0.2, window=(0.1, 0.2), allow_long="yes")


def test_a_timed_batch_replaces_the_prior_by_its_own_cost(monkeypatch):
    monkeypatch.setattr(_checks, "_SECONDS_PER_CASE_STEP", {"batch": 1.0})
    _checks.record_cost("batch", 0.1, 1e6)                 # too short to time: kept
    assert _checks.seconds_per_case_step() == 1.0
    _checks.record_cost("batch", 2.0, 1e7)
    assert _checks.seconds_per_case_step() == pytest.approx(2e-7)
