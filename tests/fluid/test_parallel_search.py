"""The parallel forms of the mirror ghosts and of the neighbour ranges give the serial results
exactly (the same ghosts in the same order; the same counts, spans and end ranks)."""

import numpy as np
import pytest

from fluid import compiled
from fluid.parallel_kernels import largest, make_mirror_ghosts
from fluid.parallel_pairs import count_ranges


def particles(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Sorted, unevenly spaced positions on [-0.5, 0.5] and smoothing lengths that vary by 4x."""
    rng = np.random.default_rng(seed)
    x = np.sort(rng.uniform(-0.5, 0.5, n))
    h = (1.0 + 3.0 * rng.uniform(size=n)) * 1.5 / n
    return x, h


@pytest.mark.parametrize("n_chunks", [1, 2, 7, 16])
@pytest.mark.parametrize("shuffled", [False, True])
def test_parallel_neighbour_ranges_are_the_serial_ones(n_chunks, shuffled):
    n = 3000
    x, h = particles(n, 1)
    order = np.arange(n, dtype=np.int64)
    if shuffled:  # positions out of index order: the ranks follow order
        perm = np.random.default_rng(2).permutation(n)
        x, h = x[perm], h[perm]
        order = np.argsort(x).astype(np.int64)
    results = []
    for count, extra in ((compiled.count_ranges, ()), (count_ranges, (n_chunks,))):
        arrays = [np.full(n, -7, dtype=np.int64) for _ in range(3)] + [np.full(2, -7, dtype=np.int64)]
        total = count(x, h, order, n, 2.6, *arrays, *extra)
        results.append((total, arrays))
    (serial_total, serial), (parallel_total, parallel) = results
    assert parallel_total == serial_total > 0
    for serial_array, parallel_array in zip(serial, parallel):
        np.testing.assert_array_equal(parallel_array, serial_array)


@pytest.mark.parametrize("active", [(True, True), (True, False), (False, True)])
def test_parallel_mirror_ghosts_are_the_serial_ones(active):
    n, capacity = 4000, 600
    x, h = particles(n, 3)
    chunk_ranks = np.linspace(0, n, 17).astype(np.int64)
    reach = 2.0 * float(compiled.largest(h, n))
    assert float(largest(h, n, chunk_ranks)) == reach / 2.0
    wall_x, wall_v = np.array([-0.5, 0.5]), np.array([0.3, -0.1])
    out = []
    for make, extra in ((compiled.make_mirror_ghosts, ()), (make_mirror_ghosts, (chunk_ranks,))):
        fields = [np.concatenate([values, np.zeros(capacity)]) for values in (x, x * 2.0, h * 3.0, h, h, h * 5.0)]
        src, side = np.zeros(capacity, dtype=np.int64), np.zeros(capacity, dtype=np.int64)
        g = make(*fields, n, wall_x, wall_v, np.array(active), reach, src, side, *extra)
        out.append((g, fields, src[:g], side[:g]))
    (g, fields, src, side), (g_p, fields_p, src_p, side_p) = out
    assert g_p == g > 0
    np.testing.assert_array_equal(src_p, src)
    np.testing.assert_array_equal(side_p, side)
    for serial_field, parallel_field in zip(fields, fields_p):
        np.testing.assert_array_equal(parallel_field[: n + g], serial_field[: n + g])


def test_parallel_mirror_ghosts_ask_for_the_capacity_they_need():
    n = 4000
    x, h = particles(n, 4)
    chunk_ranks = np.linspace(0, n, 17).astype(np.int64)
    reach = 2.0 * float(compiled.largest(h, n))
    needed = []
    for make, extra in ((compiled.make_mirror_ghosts, ()), (make_mirror_ghosts, (chunk_ranks,))):
        fields = [np.concatenate([values, np.zeros(4)]) for values in (x, x, h, h, h, h)]
        src, side = np.zeros(4, dtype=np.int64), np.zeros(4, dtype=np.int64)
        walls = (np.array([-0.5, 0.5]), np.zeros(2), np.ones(2, dtype=np.bool_))
        needed.append(make(*fields, n, *walls, reach, src, side, *extra))
    assert needed[1] == needed[0] < -4
