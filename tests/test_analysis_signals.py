"""Channel: validation, immutability, components; uniform resampling."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hbexu.analysis import Channel, resample_uniform, uniform_sample_interval_s


def _channel(values=None, time_s=None, name="head_acc", unit="g") -> Channel:
    time_s = np.arange(5) * 1e-4 if time_s is None else time_s
    values = np.arange(5.0) if values is None else values
    return Channel(name=name, unit=unit, time_s=time_s, values=values)


def test_arrays_are_private_read_only_copies():
    time_s = np.arange(5) * 1e-4
    values = np.arange(15.0).reshape(5, 3)
    channel = Channel("head_acc", "g", time_s, values)
    values[0, 0] = 99.0
    time_s[0] = -1.0
    assert channel.values[0, 0] == 0.0
    assert channel.time_s[0] == 0.0
    assert not channel.values.flags.writeable
    assert not channel.time_s.flags.writeable
    with pytest.raises(ValueError):
        channel.values[1, 1] = 5.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        channel.name = "other"  # type: ignore[misc]


def test_channels_share_the_arrays_other_channels_hold_and_check_them_once():
    """A channel built on another's time axis or values shares them (a run's 85 channels hold one time axis);
    values of the wrong length for that axis are still refused, and an array its caller made writable again is
    copied and checked anew."""
    first = _channel(values=np.arange(15.0).reshape(5, 3))
    second = first.with_values(np.ones(5), name="other")
    third = Channel("third", "g", second.time_s, first.values)
    assert second.time_s is first.time_s and third.time_s is first.time_s and third.values is first.values
    with pytest.raises(ValueError, match="5 samples but time_s has 4"):
        Channel("short", "g", np.arange(4) * 1e-4, first.values)
    with pytest.raises(ValueError, match="4 samples but time_s has 5"):
        Channel("short", "g", first.time_s, np.zeros(4))
    reopened = _channel()
    reopened.time_s.setflags(write=True)
    reopened.time_s[2] = np.nan
    with pytest.raises(ValueError, match=r"time_s\[2\] = nan is not finite"):
        Channel("again", "g", reopened.time_s, np.zeros(5))
    fresh = np.arange(5) * 1e-4
    copied = Channel("copied", "g", fresh, np.zeros(5))
    assert copied.time_s is not fresh and not np.shares_memory(copied.time_s, fresh)


def test_list_input_is_accepted_as_float():
    channel = Channel("x", "m", [0.0, 0.5, 1.0], [1, 2, 3])
    assert channel.values.dtype == float
    assert channel.n_samples == 3
    assert channel.n_components == 1
    assert channel.duration_s == 1.0


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"time_s": [0.0, 1e-4, 1e-4, 3e-4, 4e-4]}, r"strictly increasing.*time_s\[2\]"),
        ({"time_s": [0.0, 2e-4, 1e-4, 3e-4, 4e-4]}, r"strictly increasing"),
        ({"time_s": [0.0, np.nan, 2e-4, 3e-4, 4e-4]}, r"time_s\[1\] = nan is not finite"),
        ({"values": [0.0, 1.0, np.inf, 3.0, 4.0]}, r"sample 2 .* not finite"),
        ({"values": np.arange(4.0)}, r"4 samples but time_s has 5"),
        ({"values": np.zeros((5, 2))}, r"shape \(N,\) or \(N, 3\)"),
        ({"time_s": [0.0], "values": [1.0]}, r"at least 2 samples"),
        ({"name": ""}, r"name must be a non-empty string"),
        ({"unit": "g\nm"}, r"single line"),
        ({"values": ["a", "b", "c", "d", "e"]}, r"must be numeric"),
    ],
)
def test_bad_input_gives_clear_errors(kwargs, message):
    with pytest.raises(ValueError, match=message):
        _channel(**kwargs)


def test_uniform_sample_interval():
    time_s = 0.02 + np.arange(1000) * 1e-4
    assert uniform_sample_interval_s(time_s) == pytest.approx(1e-4, rel=1e-12)
    assert _channel(time_s=time_s[:5]).sample_interval_s == pytest.approx(1e-4, rel=1e-12)
    irregular = _channel(time_s=[0.0, 1e-4, 2e-4, 3.5e-4, 4e-4])
    assert not irregular.is_uniform()
    with pytest.raises(ValueError, match=r"'head_acc'.*not uniform.*resample_uniform"):
        _ = irregular.sample_interval_s


def test_component_and_resultant():
    values = np.array([[3.0, 4.0, 0.0], [0.0, 0.0, -2.0]])
    channel = Channel("head_acc", "g", [0.0, 1e-4], values)
    np.testing.assert_array_equal(channel.resultant().values, [5.0, 2.0])
    assert channel.resultant().name == "head_acc_resultant"
    np.testing.assert_array_equal(channel.component("y").values, [4.0, 0.0])
    np.testing.assert_array_equal(channel.component(2).values, [0.0, -2.0])
    with pytest.raises(ValueError, match="axis must be one of"):
        channel.component("w")
    with pytest.raises(ValueError, match="needs \\(N, 3\\)"):
        channel.resultant().resultant()


def test_resample_reproduces_a_linear_signal_on_the_new_grid():
    time_s = np.sort(np.random.default_rng(0).uniform(0.0, 0.05, 400))
    values = np.column_stack([2.0 + 30.0 * time_s, -time_s, np.full_like(time_s, 4.0)])
    channel = Channel("pos", "m", time_s, values)
    out = resample_uniform(channel, 1e-4, start_s=0.01, end_s=0.04)
    assert out.n_samples == 301
    assert out.sample_interval_s == pytest.approx(1e-4, rel=1e-9)
    assert out.time_s[0] == 0.01
    np.testing.assert_allclose(out.values[:, 0], 2.0 + 30.0 * out.time_s, rtol=1e-12)
    np.testing.assert_allclose(out.values[:, 1], -out.time_s, rtol=1e-12)
    np.testing.assert_array_equal(channel.values, values)  # input untouched


def test_resample_rejects_bad_ranges():
    channel = _channel()
    with pytest.raises(ValueError, match="sample_interval_s must be > 0 s"):
        resample_uniform(channel, 0.0)
    with pytest.raises(ValueError, match="start_s < end_s"):
        resample_uniform(channel, 1e-4, start_s=-1.0)
