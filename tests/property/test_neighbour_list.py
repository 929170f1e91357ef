"""The neighbour list (engine/neighbours.py): the right candidate pairs, in an order that
does not depend on how they were searched.

Candidates are the element pairs i < j of different bodies whose centres are closer than
r_i + r_j + skin; a row (the partners of i) is in the cell scan's order.  Scenes of
clumps are searched through the bodies' bounding spheres, scenes of spheres on the element
grid; the two searches must give the same list, bit for bit, or the per-body force sums
(which follow the list's order) would depend on the search."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from beetdem.engine import neighbours as nb

pytestmark = pytest.mark.property


def _clumps(seed, n_bodies, per_body, spread, skin):
    """Random bodies of ``per_body`` elements (radii 5–30 mm) scattered around random
    centres in a 0.5 m box, elements of a body contiguous and bodies ascending."""
    rng = np.random.default_rng(seed)
    centres = rng.uniform(0.0, 0.5, (n_bodies, 3))
    pos = (centres[:, None, :] + rng.normal(0.0, spread, (n_bodies, per_body, 3))).reshape(-1, 3)
    radius = rng.uniform(0.005, 0.03, n_bodies * per_body)
    body = np.repeat(np.arange(n_bodies, dtype=np.int64), per_body)
    return pos, radius, body, skin


def _brute_force(pos, radius, body, skin):
    n = len(radius)
    i, j = np.triu_indices(n, 1)
    d2 = np.sum((pos[i] - pos[j]) ** 2, axis=1)
    keep = (body[i] != body[j]) & (d2 < (radius[i] + radius[j] + skin) ** 2)
    return set(zip(i[keep].tolist(), j[keep].tolist()))


def _scan(pos, radius, body, skin, by_body):
    """counts and rows of one of the two searches (both passes, as build_pairs runs them)."""
    n = len(radius)
    cell = nb._grid_cells(pos, 2.0 * radius.max() + skin)
    counts = np.zeros(n, np.int64)
    scratch = np.empty((n, nb.SCAN_SCRATCH), np.int64)
    row_start = np.zeros(n + 1, np.int64)
    pair_j = np.zeros(n * n, np.int64)
    if by_body:
        body_start = nb._body_ranges(body)
        centre, rad = nb._body_spheres(pos, radius, body_start)
        nbr_start, nbr_body = nb._body_neighbours(centre, rad, skin)
        args = (pos, radius, body, skin, cell, body_start, centre, rad, nbr_start, nbr_body,
                row_start, pair_j, counts)
        scan = nb._scan_pairs_by_body
    else:
        bucket_start, order, mask = nb._hashed_buckets(cell)
        args = (pos, radius, body, skin, cell, bucket_start, order, mask, row_start, pair_j, counts)
        scan = nb._scan_pairs
    scan(*args, True, scratch)
    row_start[1:] = np.cumsum(counts)
    scan(*args, False, scratch)
    return counts.copy(), pair_j[:row_start[-1]].copy()


def _build(pos, radius, body, skin):
    n = len(radius)
    cap = n * n
    row_start = np.zeros(n + 1, np.int64)
    pair_i, pair_j = np.zeros(cap, np.int64), np.zeros(cap, np.int64)
    hist, rhist = np.zeros((cap, 4)), np.zeros((cap, 3))
    col_start, col_pair = np.zeros(n + 1, np.int64), np.zeros(cap, np.int64)
    total = nb.build_pairs(pos, radius, body, skin, row_start, pair_i, pair_j, hist, rhist,
                           col_start, col_pair)
    return set(zip(pair_i[:total].tolist(), pair_j[:total].tolist()))


scenes = st.builds(_clumps, st.integers(0, 2**32 - 1), st.integers(2, 40), st.integers(1, 14),
                   st.sampled_from([0.005, 0.02, 0.05]), st.sampled_from([0.001, 0.01, 0.04]))


@settings(max_examples=40, deadline=None)
@given(scenes)
def test_the_list_holds_exactly_the_pairs_of_different_bodies_within_the_skin(scene):
    assert _build(*scene) == _brute_force(*scene)


@settings(max_examples=40, deadline=None)
@given(scenes)
def test_searching_through_the_bodies_gives_the_grid_scans_list_in_its_order(scene):
    counts_grid, rows_grid = _scan(*scene, by_body=False)
    counts_body, rows_body = _scan(*scene, by_body=True)
    assert np.array_equal(counts_body, counts_grid)
    assert np.array_equal(rows_body, rows_grid)


def test_rows_longer_than_the_scan_scratch_are_rescanned_in_the_same_order():
    """Thirty one-element bodies crowded around a 14-element clump, in a skin as wide as the
    scene: row lengths beyond SCAN_SCRATCH (32), where the fill pass scans again."""
    pos, radius, body, skin = _clumps(7, 40, 3, 0.05, 0.4)
    counts_grid, rows_grid = _scan(pos, radius, body, skin, by_body=False)
    assert counts_grid.max() > nb.SCAN_SCRATCH
    counts_body, rows_body = _scan(pos, radius, body, skin, by_body=True)
    assert np.array_equal(counts_body, counts_grid) and np.array_equal(rows_body, rows_grid)


def test_bodies_out_of_order_are_searched_on_the_element_grid():
    """The body search needs each body's elements contiguous; otherwise build_pairs must not
    take it (the layout check returns no ranges) and still finds every pair."""
    pos, radius, body, skin = _clumps(3, 10, 4, 0.02, 0.01)
    shuffled = body[::-1].copy()
    assert nb._body_ranges(shuffled).shape[0] == 0
    assert _build(pos, radius, shuffled, skin) == _brute_force(pos, radius, shuffled, skin)
