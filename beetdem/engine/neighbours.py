"""O(N) neighbour search: a hashed cell grid with a Verlet skin.

Candidate pairs (i < j, different bodies, centre distance < r_i + r_j + skin)
are stored row-wise by i (CSR: ``row_start``, ``pair_j``), built in two
parallel passes (count, fill) in a fixed order, so the list is identical for
any thread count; the counting pass keeps up to ``SCAN_SCRATCH`` partners per
element, which the fill pass copies instead of scanning again.  The pair arrays
have a capacity with headroom; a build that needs more returns the required size
and changes nothing, and Python grows the arrays.  Tangential and rolling history of pairs that survive a rebuild is
carried over by looking j up in i's old row (the tangential history is 4 floats:
δt and the stiffness that stored it, :func:`contact_law.tangential_mindlin`).
A column index (the pairs in which an element is j) is built serially for the
per-body reduction.
"""

import math

import numpy as np

from beetdem._jit import kernel, prange

_P1, _P2, _P3 = 73856093, 19349663, 83492791
SCAN_SCRATCH = 32
"""Partners per element kept from the counting scan (more: that element is scanned again)."""


@kernel
def _bucket(ix, iy, iz, mask):
    return ((ix * _P1) ^ (iy * _P2) ^ (iz * _P3)) & mask


@kernel(parallel=True, borrow=True)
def _scan_pairs(elem_pos, elem_radius, elem_body, skin, cell, bucket_start, order, mask,
                row_start, pair_j, counts, count_only, scratch):
    """Candidate partners j of every element i, in a fixed order (the 27 cells
    dx, dy, dz = −1..1 lexicographically, within a cell by ascending index).

    count_only: count them into counts[i] and keep the first ``scratch.shape[1]`` of
    them in scratch[i]; else write them to pair_j[row_start[i]:], copied from scratch
    when they all fit there (the same list), else scanned again."""
    n = elem_pos.shape[0]
    cap = scratch.shape[1]
    for i in prange(n):
        if not count_only and counts[i] <= cap:
            base = row_start[i]
            for k in range(counts[i]):
                pair_j[base + k] = scratch[i, k]
            continue
        k = 0
        base = row_start[i]
        for dx in range(-1, 2):
            for dy in range(-1, 2):
                for dz in range(-1, 2):
                    cx, cy, cz = cell[i, 0] + dx, cell[i, 1] + dy, cell[i, 2] + dz
                    b = _bucket(cx, cy, cz, mask)
                    # a bucket lists its elements by ascending index: skip to those > i
                    s0 = bucket_start[b]
                    s1 = bucket_start[b + 1]
                    while s0 < s1 and order[s0] <= i:
                        s0 += 1
                    for s in range(s0, s1):
                        j = np.uint64(order[s])   # unsigned: no wrap-around on the gathers
                        if elem_body[j] == elem_body[i]:
                            continue
                        if cell[j, 0] != cx or cell[j, 1] != cy or cell[j, 2] != cz:
                            continue
                        rx = elem_pos[i, 0] - elem_pos[j, 0]
                        ry = elem_pos[i, 1] - elem_pos[j, 1]
                        rz = elem_pos[i, 2] - elem_pos[j, 2]
                        cut = elem_radius[i] + elem_radius[j] + skin
                        if rx * rx + ry * ry + rz * rz < cut * cut:
                            if not count_only:
                                pair_j[base + k] = j
                            elif k < cap:
                                scratch[i, k] = j
                            k += 1
        counts[i] = k


@kernel(parallel=True, borrow=True)
def _carry_history(row_start, pair_j, old_row_start, old_pair_j, old_hist, old_rhist, hist, rhist):
    n = row_start.shape[0] - 1
    for i in prange(n):
        for p in range(row_start[i], row_start[i + 1]):
            j = pair_j[p]
            hist[p, 3] = 0.0
            for c in range(3):
                hist[p, c] = 0.0
                rhist[p, c] = 0.0
            for q in range(old_row_start[i], old_row_start[i + 1]):
                if old_pair_j[q] == j:
                    hist[p, 3] = old_hist[q, 3]
                    for c in range(3):
                        hist[p, c] = old_hist[q, c]
                        rhist[p, c] = old_rhist[q, c]
                    break


@kernel
def build_pairs(elem_pos, elem_radius, elem_body, skin, row_start, pair_i, pair_j, hist, rhist,
                col_start, col_pair):
    """Rebuild the candidate pair list in place; returns the number of pairs, or
    minus the number needed if it exceeds the arrays' capacity (nothing changed)."""
    n = elem_pos.shape[0]
    h = 2.0 * np.max(elem_radius) + skin
    size = 1
    while size < 2 * n:
        size *= 2
    mask = size - 1
    cell = np.empty((n, 3), np.int64)
    bucket = np.empty(n, np.int64)
    for e in range(n):
        ix = int(math.floor(elem_pos[e, 0] / h))
        iy = int(math.floor(elem_pos[e, 1] / h))
        iz = int(math.floor(elem_pos[e, 2] / h))
        cell[e, 0], cell[e, 1], cell[e, 2] = ix, iy, iz
        bucket[e] = _bucket(ix, iy, iz, mask)
    bucket_start = np.zeros(size + 1, np.int64)
    for e in range(n):
        bucket_start[bucket[e] + 1] += 1
    for b in range(size):
        bucket_start[b + 1] += bucket_start[b]
    # elements ordered by bucket, ties by index: the stable argsort of ``bucket``, by counting
    order = np.empty(n, np.int64)
    fill = bucket_start[:size].copy()
    for e in range(n):
        order[fill[bucket[e]]] = e
        fill[bucket[e]] += 1
    counts = np.zeros(n, np.int64)
    scratch = np.empty((n, SCAN_SCRATCH), np.int64)
    _scan_pairs(elem_pos, elem_radius, elem_body, skin, cell, bucket_start, order, mask,
                row_start, pair_j, counts, True, scratch)
    total = counts.sum()
    if total > pair_j.shape[0]:
        return -total
    n_old = row_start[n]
    old_row_start = row_start.copy()
    old_pair_j = pair_j[:n_old].copy()
    old_hist = hist[:n_old].copy()
    old_rhist = rhist[:n_old].copy()
    row_start[0] = 0
    for i in range(n):
        row_start[i + 1] = row_start[i] + counts[i]
    _scan_pairs(elem_pos, elem_radius, elem_body, skin, cell, bucket_start, order, mask,
                row_start, pair_j, counts, False, scratch)
    _carry_history(row_start, pair_j, old_row_start, old_pair_j, old_hist, old_rhist, hist, rhist)
    for i in range(n):
        for p in range(row_start[i], row_start[i + 1]):
            pair_i[p] = i
    for e in range(n + 1):
        col_start[e] = 0
    for p in range(total):
        col_start[pair_j[p] + 1] += 1
    for e in range(n):
        col_start[e + 1] += col_start[e]
    fill = col_start[:n].copy()
    for p in range(total):
        j = pair_j[p]
        col_pair[fill[j]] = p
        fill[j] += 1
    return total
