"""The pulling experiment's summary: discarded trials are counted and listed with their
reasons, never averaged in; --only selects trials and refuses bad ones."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from benchmarks.pulling_experiment import main, summarise

errors = st.floats(0.0, 50.0)
rows = st.lists(st.one_of(st.tuples(errors, errors), st.none()), min_size=1, max_size=12)


@settings(max_examples=40, deadline=None)
@given(rows)
def test_discarded_trials_are_listed_with_their_reason_and_not_averaged(draws):
    table = [{"trial": k, "discarded": True, "reason": f"reason {k}"} if d is None else
             {"trial": k, "discarded": False, "position_error_mm": d[0],
              "orientation_error_deg": d[1]} for k, d in enumerate(draws)]
    result = summarise(table, 1.0)
    dropped = [k for k, d in enumerate(draws) if d is None]
    assert result["discarded"] == len(dropped)
    assert result["discarded_trials"] == {k: f"reason {k}" for k in dropped}
    kept = np.array([d for d in draws if d is not None]).reshape(-1, 2)
    for column, key in enumerate(("position_error_mm", "orientation_error_deg")):
        if len(kept) == 0:
            assert result[key] is None
        else:
            assert result[key] == pytest.approx([kept[:, column].mean(), kept[:, column].std()])


@pytest.mark.parametrize("only", ["80", "3,x", "3,3", "-1"])
def test_bad_trial_selection_exits_2_before_any_work(only, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--only", only])
    assert exit_.value.code == 2
    assert "--only" in capsys.readouterr().err
