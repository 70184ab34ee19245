"""Skill-based selection of lag and dimension."""

from dataclasses import replace

import numpy as np
import pytest

from chaosynth.embedding import estimate_embedding, select_by_skill
from chaosynth.errors import ParameterError
from chaosynth.predict import make_predictor
from signals import lorenz_x


@pytest.fixture(scope="module")
def lorenz():
    return lorenz_x(1500)[:, None]


def test_base_is_scored_first_and_never_beaten_by_a_worse_choice(lorenz):
    sel = select_by_skill(lorenz, n_origins=8, model_options=dict(local_linear=True))
    base = estimate_embedding(lorenz, keep_curves=False)
    assert sel.base.lags.tolist() == base.lags.tolist() and sel.base.dims.tolist() == base.dims.tolist()
    first = sel.table[0]
    assert first.lags == tuple(base.lags.tolist()) and first.dims == tuple(base.dims.tolist())
    assert first.score == sel.base_score
    assert sel.score == min(c.score for c in sel.table) <= sel.base_score
    assert 0.75 * base.lags[0] - 1 <= sel.estimate.lags[0] <= 1.25 * base.lags[0] + 1
    s = sel.summary()
    assert s["mi_fnn"]["lags"] == base.lags.tolist() and s["skill"]["score"] == sel.score
    again = select_by_skill(lorenz, n_origins=8, model_options=dict(local_linear=True))
    assert [c.score for c in again.table] == [c.score for c in sel.table]


def test_skill_repairs_an_underembedded_base(lorenz):
    base = estimate_embedding(lorenz, keep_curves=False)
    bad = replace(base, dims=np.array([1]))  # one delay coordinate cannot unfold Lorenz
    sel = select_by_skill(lorenz, estimate=bad, n_origins=8, lag_factors=(), dim_offsets=(1, 2))
    assert sel.estimate.dims[0] >= 2 and sel.estimate.dim_rules[0] == "skill"
    assert sel.score < 0.5 * sel.base_score


def test_tuning_k_and_h_and_the_predictor_option_agree(lorenz):
    sel = select_by_skill(lorenz, n_origins=6, lag_factors=(), dim_offsets=(), tune_kh=True)
    assert len(sel.table) == 1 + 3 * 4 - 1  # base, then the K x H grid without the default pair
    assert sel.score <= sel.base_score
    m = make_predictor(
        "kernel", select="skill", select_options=dict(n_origins=6, lag_factors=(), dim_offsets=(), tune_kh=True)
    ).fit(lorenz)
    assert m.selection_.score == sel.score
    assert (m.neighbours_, m.bandwidth_) == (sel.neighbours, sel.bandwidth)
    summ = m.summary()  # what callers read: the same choice
    assert summ.selection is m.selection_ and (summ.neighbours, summ.bandwidth) == (sel.neighbours, sel.bandwidth)
    assert summ.estimate.lags.tolist() == sel.estimate.lags.tolist()
    direct = make_predictor("kernel", estimate=sel.estimate, neighbours=sel.neighbours, bandwidth=sel.bandwidth).fit(
        lorenz
    )
    np.testing.assert_array_equal(m.forecast(30), direct.forecast(30))


def test_default_kernel_model_is_unchanged_by_the_option(lorenz):
    a = make_predictor("kernel").fit(lorenz)
    assert a.selection_ is None
    np.testing.assert_array_equal(a.forecast(20), make_predictor("kernel", select="mi-fnn").fit(lorenz).forecast(20))


def test_bad_requests_name_themselves(lorenz):
    with pytest.raises(ParameterError, match="validation"):
        select_by_skill(lorenz, validation=0.9)
    with pytest.raises(ParameterError, match="too few"):
        select_by_skill(lorenz[:15])
    with pytest.raises(ParameterError, match="select"):
        make_predictor("kernel", select="best")
    with pytest.raises(ParameterError, match="lags or dims"):
        make_predictor("kernel", select="skill", lags=3).fit(lorenz)
