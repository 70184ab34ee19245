import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from chaosynth.embedding import DelayLayout, cap_layout, embed, reconstruct
from chaosynth.errors import ParameterError


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(st.integers(1, 5), st.integers(1, 5)), min_size=1, max_size=5),
    st.integers(0, 30),
    st.integers(0, 2**31 - 1),
)
def test_reconstruct_of_embed_is_exact(spec, extra, seed):
    lags, dims = zip(*spec)
    layout = DelayLayout(lags, dims)
    t = layout.span + 1 + extra
    x = np.random.default_rng(seed).standard_normal((t, len(spec)))
    rows = embed(x, layout)
    assert rows.shape == (t - layout.span, layout.width)
    for mode in ("newest", "mean"):
        back = reconstruct(rows, layout, head=x[: layout.span], mode=mode)
        np.testing.assert_allclose(back, x, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(reconstruct(rows, layout, head=x[: layout.span]), x)


def test_rows_are_time_aligned_for_unequal_spans():
    t = 40
    x = np.stack([np.arange(t), 100 + np.arange(t), 200 + np.arange(t)], 1).astype(float)
    layout = DelayLayout([3, 1, 2], [3, 2, 1])  # spans 6, 1, 0
    rows = embed(x, layout)
    # every block's newest entry is the same time step
    newest = rows[:, layout.newest_columns]
    np.testing.assert_array_equal(newest[:, 1] - 100, newest[:, 0])
    np.testing.assert_array_equal(newest[:, 2] - 200, newest[:, 0])
    np.testing.assert_array_equal(newest[:, 0], np.arange(6, t))
    # consecutive rows are one step apart in every column
    np.testing.assert_array_equal(np.diff(rows, axis=0), 1.0)


def test_cap_keeps_rows_for_a_75_frame_clip():
    layout = DelayLayout([10, 5, 2], [9, 6, 4])
    capped, report = cap_layout(layout, 75)
    assert capped.span <= 25
    assert report.n_capped == 1 and report.original_span == 80
    assert capped.dims.tolist()[2] == 4  # untouched channel


def test_embed_too_short_names_the_problem():
    with pytest.raises(ParameterError, match="too short"):
        embed(np.zeros((5, 1)), DelayLayout([3], [3]))
