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

A row's order is the cell scan's: the 27 cells of size 2 max r + skin around i's
(dx, dy, dz = −1..1 lexicographically), within a cell ascending j.  The per-body
sums follow it, so it is part of the result.  Scenes of clumps (at least
``BY_BODY_MIN_ELEMENTS`` elements per body on average) find the same partners
through the bodies' bounding spheres instead — a body-level grid, then only the
elements of neighbouring bodies near i — and sort each row into the scan's order
(:func:`_row_key`): the same list, bit for bit, for about a third of the work on a
pile of beets (each cell of the element grid holds a whole beet's elements, most of
them out of reach).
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
def _grid_cells(pos, h):
    """Integer cell coordinates floor(x / h) of each row of ``pos``."""
    n = pos.shape[0]
    cell = np.empty((n, 3), np.int64)
    for e in range(n):
        cell[e, 0] = int(math.floor(pos[e, 0] / h))
        cell[e, 1] = int(math.floor(pos[e, 1] / h))
        cell[e, 2] = int(math.floor(pos[e, 2] / h))
    return cell


@kernel
def _hashed_buckets(cell):
    """Hash table of the cells: ``order`` lists the rows by bucket, ties by ascending row
    (the stable argsort of the bucket, by counting); bucket b holds
    order[bucket_start[b]:bucket_start[b + 1]].  Returns (bucket_start, order, mask)."""
    n = cell.shape[0]
    size = 1
    while size < 2 * n:
        size *= 2
    mask = size - 1
    bucket = np.empty(n, np.int64)
    for e in range(n):
        bucket[e] = _bucket(cell[e, 0], cell[e, 1], cell[e, 2], mask)
    bucket_start = np.zeros(size + 1, np.int64)
    for e in range(n):
        bucket_start[bucket[e] + 1] += 1
    for b in range(size):
        bucket_start[b + 1] += bucket_start[b]
    order = np.empty(n, np.int64)
    fill = bucket_start[:size].copy()
    for e in range(n):
        order[fill[bucket[e]]] = e
        fill[bucket[e]] += 1
    return bucket_start, order, mask


@kernel
def _body_ranges(elem_body):
    """body_start (elements of body b are body_start[b]:body_start[b + 1]) if every body's
    elements are contiguous and the bodies ascending (the Scene's layout), else an empty array."""
    n = elem_body.shape[0]
    if n == 0:
        return np.zeros(0, np.int64)
    for e in range(n):
        if elem_body[e] < 0 or (e > 0 and elem_body[e] < elem_body[e - 1]):
            return np.zeros(0, np.int64)
    nb = elem_body[n - 1] + 1
    start = np.zeros(nb + 1, np.int64)
    for e in range(n):
        start[elem_body[e] + 1] += 1
    for b in range(nb):
        start[b + 1] += start[b]
    return start


@kernel
def _body_spheres(elem_pos, elem_radius, body_start):
    """Bounding sphere of each body's elements: centre c_b the mean of the element centres,
    radius ρ_b = max_e |x_e − c_b| + r_e [m]."""
    nb = body_start.shape[0] - 1
    centre = np.empty((nb, 3))
    rad = np.empty(nb)
    for b in range(nb):
        e0, e1 = body_start[b], body_start[b + 1]
        cx, cy, cz = 0.0, 0.0, 0.0
        for e in range(e0, e1):
            cx += elem_pos[e, 0]
            cy += elem_pos[e, 1]
            cz += elem_pos[e, 2]
        m = float(e1 - e0)
        cx, cy, cz = cx / m, cy / m, cz / m
        r = 0.0
        for e in range(e0, e1):
            d = math.sqrt((elem_pos[e, 0] - cx) ** 2 + (elem_pos[e, 1] - cy) ** 2
                          + (elem_pos[e, 2] - cz) ** 2) + elem_radius[e]
            r = max(r, d)
        centre[b, 0], centre[b, 1], centre[b, 2] = cx, cy, cz
        rad[b] = r
    return centre, rad


@kernel
def _body_neighbours(centre, rad, skin):
    """Every other body whose bounding sphere comes within the skin of body a's
    (|c_a − c_b| < ρ_a + ρ_b + skin, with a relative margin of 1e-9 on the square so that
    rounding can only add bodies): CSR (nbr_start, nbr_body), both directions, each pair
    found once (b > a) on a hashed grid of the centres."""
    nb = centre.shape[0]
    h = (2.0 * np.max(rad) + skin) * (1.0 + 1e-6)
    cell = _grid_cells(centre, h)
    bucket_start, order, mask = _hashed_buckets(cell)
    cap = 16 * nb
    while True:
        near_a = np.empty(cap, np.int64)
        near_b = np.empty(cap, np.int64)
        m = 0
        for a in range(nb):
            for dx in range(-1, 2):
                for dy in range(-1, 2):
                    for dz in range(-1, 2):
                        cx, cy, cz = cell[a, 0] + dx, cell[a, 1] + dy, cell[a, 2] + dz
                        bk = _bucket(cx, cy, cz, mask)
                        s0, s1 = bucket_start[bk], bucket_start[bk + 1]
                        while s0 < s1 and order[s0] <= a:
                            s0 += 1
                        for s in range(s0, s1):
                            b = order[s]
                            if cell[b, 0] != cx or cell[b, 1] != cy or cell[b, 2] != cz:
                                continue
                            reach = rad[a] + rad[b] + skin
                            d2 = ((centre[a, 0] - centre[b, 0]) ** 2 + (centre[a, 1] - centre[b, 1]) ** 2
                                  + (centre[a, 2] - centre[b, 2]) ** 2)
                            if d2 < reach * reach * (1.0 + 1e-9):
                                if m < cap:
                                    near_a[m] = a
                                    near_b[m] = b
                                m += 1
        if m <= cap:
            break
        cap = m
    nbr_start = np.zeros(nb + 1, np.int64)
    for k in range(m):
        nbr_start[near_a[k] + 1] += 1
        nbr_start[near_b[k] + 1] += 1
    for a in range(nb):
        nbr_start[a + 1] += nbr_start[a]
    nbr_body = np.empty(nbr_start[nb], np.int64)
    fill = nbr_start[:nb].copy()
    for k in range(m):
        a, b = near_a[k], near_b[k]
        nbr_body[fill[a]] = b
        fill[a] += 1
        nbr_body[fill[b]] = a
        fill[b] += 1
    return nbr_start, nbr_body


@kernel(borrow=True)
def _row_key(cell, i, j, n):
    """Sort key of partner j in element i's row: the cell scan's order (the 27 neighbour cells
    dx, dy, dz = −1..1 lexicographically, then ascending index)."""
    return (((cell[j, 0] - cell[i, 0] + 1) * 9 + (cell[j, 1] - cell[i, 1] + 1) * 3
             + (cell[j, 2] - cell[i, 2] + 1)) * n + j)


@kernel(parallel=True, borrow=True)
def _scan_pairs_by_body(elem_pos, elem_radius, elem_body, skin, cell, body_start, centre, rad,
                        nbr_start, nbr_body, row_start, pair_j, counts, count_only, scratch):
    """The candidate partners of :func:`_scan_pairs`, the same list in the same order, found
    through the bodies instead of the element grid: only the elements of the neighbour bodies
    (:func:`_body_neighbours`) whose bounding sphere comes within r_i + skin of element i are
    tested, and each row is kept sorted by :func:`_row_key`.  A partner more than one cell
    away in some direction is left out, as the cell scan leaves it out (it can be within the
    cut-off only by rounding).  For clumps (a beet: 14 elements) this tests about a tenth of
    the elements the cell scan visits; the arguments shared with :func:`_scan_pairs` mean
    the same."""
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
        a = elem_body[i]
        xi, yi, zi, ri = elem_pos[i, 0], elem_pos[i, 1], elem_pos[i, 2], elem_radius[i]
        for q in range(nbr_start[a], nbr_start[a + 1]):
            b = nbr_body[q]
            e1 = body_start[b + 1]
            if e1 <= i + 1:
                continue   # every element of b has an index <= i
            reach = ri + rad[b] + skin
            if ((xi - centre[b, 0]) ** 2 + (yi - centre[b, 1]) ** 2
                    + (zi - centre[b, 2]) ** 2) >= reach * reach * (1.0 + 1e-9):
                continue
            for j in range(max(body_start[b], i + 1), e1):
                if (abs(cell[j, 0] - cell[i, 0]) > 1 or abs(cell[j, 1] - cell[i, 1]) > 1
                        or abs(cell[j, 2] - cell[i, 2]) > 1):
                    continue
                rx = xi - elem_pos[j, 0]
                ry = yi - elem_pos[j, 1]
                rz = zi - elem_pos[j, 2]
                cut = ri + elem_radius[j] + skin
                if rx * rx + ry * ry + rz * rz < cut * cut:
                    key = _row_key(cell, i, j, n)
                    if not count_only:
                        m = k
                        while m > 0 and _row_key(cell, i, pair_j[base + m - 1], n) > key:
                            pair_j[base + m] = pair_j[base + m - 1]
                            m -= 1
                        pair_j[base + m] = j
                    elif k < cap:
                        m = k
                        while m > 0 and _row_key(cell, i, scratch[i, m - 1], n) > key:
                            scratch[i, m] = scratch[i, m - 1]
                            m -= 1
                        scratch[i, m] = j
                    k += 1
        counts[i] = k


BY_BODY_MIN_ELEMENTS = 2.0
"""Mean elements per body from which :func:`build_pairs` searches through the bodies
(:func:`_scan_pairs_by_body`; same list, found faster for clumps) instead of the element grid."""


@kernel
def build_pairs(elem_pos, elem_radius, elem_body, skin, row_start, pair_i, pair_j, hist, rhist,
                col_start, col_pair):
    """Rebuild the candidate pair list in place; returns the number of pairs, or
    minus the number needed if it exceeds the arrays' capacity (nothing changed).

    The list does not depend on how it is searched: the element grid (:func:`_scan_pairs`)
    or, for scenes of clumps, the bodies' bounding spheres (:func:`_scan_pairs_by_body`)."""
    n = elem_pos.shape[0]
    h = 2.0 * np.max(elem_radius) + skin
    cell = _grid_cells(elem_pos, h)
    body_start = _body_ranges(elem_body)
    by_body = body_start.shape[0] > 0 and n >= BY_BODY_MIN_ELEMENTS * (body_start.shape[0] - 1)
    if by_body:
        centre, rad = _body_spheres(elem_pos, elem_radius, body_start)
        nbr_start, nbr_body = _body_neighbours(centre, rad, skin)
        bucket_start, order, mask = np.zeros(1, np.int64), np.zeros(1, np.int64), 0
    else:
        bucket_start, order, mask = _hashed_buckets(cell)
        centre, rad = np.zeros((1, 3)), np.zeros(1)
        nbr_start, nbr_body = np.zeros(1, np.int64), np.zeros(1, np.int64)
    counts = np.zeros(n, np.int64)
    scratch = np.empty((n, SCAN_SCRATCH), np.int64)
    if by_body:
        _scan_pairs_by_body(elem_pos, elem_radius, elem_body, skin, cell, body_start, centre, rad,
                            nbr_start, nbr_body, row_start, pair_j, counts, True, scratch)
    else:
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
    if by_body:
        _scan_pairs_by_body(elem_pos, elem_radius, elem_body, skin, cell, body_start, centre, rad,
                            nbr_start, nbr_body, row_start, pair_j, counts, False, scratch)
    else:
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
