# Copyright 2026 grasp_stiffness_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.
"""bag/index_stats.py: summary.json's statistics in bounded memory equal numpy's on all data."""
from grasp_stiffness_ros.bag import index_stats
from grasp_stiffness_ros.bag.index_stats import IndexStats
import numpy as np
import pytest


def _feed(values, windows=4, spill_dir=None):
    stats = IndexStats(spill_dir=spill_dir)
    stamps = 1_000_000_000 + 1_000_000 * np.arange(len(values), dtype=np.int64)
    for rows in np.array_split(np.arange(len(values)), windows):
        stats.add(stamps[rows], values[rows])
    return stats, stamps


def _cases(rng):
    yield np.array([3.5])
    yield np.array([2.0, -1.0])
    yield np.array([np.nan, np.inf, -np.inf])            # nothing finite
    yield np.array([-0.5, np.nan, 7.25, -np.inf, 1e-300, -1e300])
    yield rng.integers(-3, 3, size=1001).astype(float)    # many ties
    yield np.r_[np.full(500, 1.0), np.full(500, 2.0)]      # the two middles differ
    for n in (1, 2, 5, 64, 777, 4096):
        yield rng.normal(size=n) * 10.0 ** rng.integers(-12, 12, size=n)
    yield np.r_[rng.normal(size=300), np.full(40, np.nan)]


@pytest.mark.parametrize('block', [3, 64, index_stats.BLOCK_VALUES])
def test_median_min_max_equal_numpy(monkeypatch, tmp_path, block):
    # Small blocks force the temporary file and several read-back blocks per radix pass.
    monkeypatch.setattr(index_stats, 'BLOCK_VALUES', block)
    rng = np.random.default_rng(7)
    for values in _cases(rng):
        stats, stamps = _feed(values, spill_dir=tmp_path)
        finite = values[np.isfinite(values)]
        assert stats.samples == len(values)
        assert stats.duration_s == ((stamps[-1] - stamps[0]) / 1e9 if len(values) > 1 else 0.0)
        if finite.size:
            assert stats.median() == float(np.median(finite))   # exactly, not approximately
            assert (stats.min, stats.max) == (float(finite.min()), float(finite.max()))
        else:
            assert stats.median() is None and stats.min is None and stats.max is None
        stats.close()
    assert list(tmp_path.iterdir()) == []   # the temporary file is anonymous


def test_the_result_does_not_depend_on_the_windows():
    values = np.random.default_rng(3).normal(size=5000)
    medians = {_feed(values, windows=w)[0].median() for w in (1, 2, 7, 5000)}
    assert medians == {float(np.median(values))}


def test_statistics_stay_after_close_and_adding_after_close_is_an_error():
    values = np.arange(10.0)
    stats, _ = _feed(values)
    stats.close()
    assert stats.median() == 4.5 and stats.samples == 10
    with pytest.raises(ValueError, match='after close'):
        stats.add(np.array([1]), np.array([1.0]))


def test_keys_keep_the_order_of_the_doubles():
    values = np.array([-np.inf, -1e300, -1.0, -1e-300, -0.0, 0.0, 1e-300, 1.0, 1e300, np.inf])
    keys = index_stats._keys(values)
    assert np.all(np.diff(keys.astype(object)) > 0)
    assert [index_stats._value(int(k)) for k in keys] == values.tolist()


def test_a_temporary_file_that_cannot_be_written_leaves_the_median_none_and_says_why(
        monkeypatch):
    def full(*args, **kwargs):
        raise OSError(28, 'No space left on device')
    monkeypatch.setattr(index_stats, 'BLOCK_VALUES', 4)
    monkeypatch.setattr(index_stats.tempfile, 'TemporaryFile', full)
    values = np.arange(20.0)
    stats, _ = _feed(values)
    assert stats.median() is None and 'No space left' in stats.error
    assert (stats.samples, stats.min, stats.max) == (20, 0.0, 19.0)   # these need no file
    stats.close()
