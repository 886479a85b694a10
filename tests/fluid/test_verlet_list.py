"""The reused neighbour search finds exactly the full search's pairs, in an order that does not
depend on when it last searched."""

import numpy as np
import pytest
from fluid_test_support import fig7_config, sod_config

from fluid import SPHSolver, WallPath
from fluid.neighbours import PairList, brute_force_pair_count
from fluid.verlet_list import VerletPairList

PAIR_RULES = {"arithmetic": 0, "eq25": 1, "harmonic": 2}


def pair_table(pairs, n):
    """Pairs as rows (i, j, dx, w, gw), sorted by (i, j), for set comparisons."""
    rows = np.column_stack([pairs.i[:n], pairs.j[:n], pairs.dx[:n], pairs.w[:n], pairs.gw[:n]])
    return rows[np.lexsort((rows[:, 1], rows[:, 0]))]


class CheckedPairs(VerletPairList):
    """The solver's pair list, compared at every stage with a full search of the same state."""

    def __init__(self, n_real):
        super().__init__(n_real, 2 * n_real)
        self.full = PairList(2 * n_real)
        self.stages = 0

    def build(self, *args):
        n = super().build(*args)
        assert self.full.build(*args) == n
        assert np.array_equal(pair_table(self, n), pair_table(self.full, n))
        self.stages += 1
        return n


@pytest.mark.parametrize(
    "config, t_end, path",
    [
        (sod_config(800), 0.15, None),
        (
            fig7_config(
                800,
                left_wall="moving",
                effects={
                    "artificial_viscosity": {},
                    "mirror_particles": {},
                    "variable_smoothing_length": {},
                    "wall_repulsion": {},
                },
            ),
            3e-4,
            WallPath.linear(0.0, 3e-4, 0.0, 6e-3, 0.0, 20.0),
        ),
    ],
    ids=["sod", "fig7-piston"],
)
def test_every_stage_has_the_pairs_of_a_full_search_with_few_searches(config, t_end, path):
    solver = SPHSolver(config)
    pairs = solver._ws.pairs = CheckedPairs(solver._ws.n_real)
    solver.advance(t_end, left=path)
    assert pairs.stages > 500
    # the point of the reuse: a full search on only a few per cent of the stages
    assert pairs.searches < 0.05 * pairs.stages


def test_results_do_not_depend_on_when_the_search_was_last_done():
    class AlwaysSearch(VerletPairList):
        def build(self, *args):
            self._kept = False
            return super().build(*args)

    config = fig7_config(200, left_wall="moving")
    path = WallPath.hermite(0.0, 2e-4, 0.0, 3e-3, 0.0, 25.0)
    runs = []
    for pair_list in (VerletPairList, AlwaysSearch):
        solver = SPHSolver(config)
        solver._ws.pairs = pair_list(solver._ws.n_real, 16)
        solver.advance(2e-4, left=path)
        runs.append(solver.fields())
    assert runs[1]["x"].size == 200
    for key in runs[0]:
        assert np.array_equal(runs[0][key], runs[1][key]), key


def test_the_index_order_fast_path_gives_the_general_paths_results():
    class GeneralPath(VerletPairList):
        def _search(self, *args):
            super()._search(*args)
            assert self.in_index_order  # equal-mass particles are placed in index order
            self.in_index_order = False

    runs = []
    for pair_list in (VerletPairList, GeneralPath):
        solver = SPHSolver(sod_config(300))
        solver._ws.pairs = pair_list(solver._ws.n_real, 16)
        solver.advance(0.05)
        runs.append(solver.fields())
    for key in runs[0]:
        assert np.array_equal(runs[0][key], runs[1][key]), key


@pytest.mark.parametrize("rule", sorted(PAIR_RULES))
def test_random_particles_with_ghosts_before_and_after_moving(rule):
    rng = np.random.default_rng(11)
    n_real, n_ghost = 300, 40
    lattice = (np.arange(n_real) + 0.5 + rng.uniform(-0.3, 0.3, n_real)) / n_real
    # real indices in random order along x; ghosts left of, right of and among the particles
    ghosts = np.concatenate(
        [rng.uniform(-0.1, 0.0, n_ghost // 2), rng.uniform(1.0, 1.1, 10), rng.uniform(0.0, 1.0, 10)]
    )
    x = np.concatenate([rng.permutation(lattice), rng.permutation(ghosts)])
    h = rng.uniform(0.002, 0.02, n_real + n_ghost)  # a factor 10 between neighbours
    args = (n_real + n_ghost, n_real, 0, 2.0, PAIR_RULES[rule])
    verlet, full = VerletPairList(n_real, 4), PairList(4)  # too small: both must grow
    searches = []
    for step in range(30):
        n = verlet.build(x, h, *args)
        assert n == full.build(x, h, *args) == brute_force_pair_count(x, h, *args[:2], 2.0, PAIR_RULES[rule])
        assert np.array_equal(pair_table(verlet, n), pair_table(full, n))
        assert np.all(verlet.i[:n] < verlet.j[:n]) and np.all(verlet.i[:n] < n_real)
        searches.append(verlet.searches)
        x[:n_real] += rng.normal(0.0, 2e-5, n_real)  # small moves: the search is reused
        h *= 1.0 + rng.normal(0.0, 1e-3, h.size)
        if step == 20:  # two neighbours change places: a new search is needed
            a, b = np.argsort(x[:n_real])[[100, 101]]
            x[[a, b]] = x[[b, a]]
        if step in (24, 26):  # h grows past the skin in two steps: neighbours come into reach
            h *= 1.25
    assert searches[19] < 10  # mostly reused
    assert searches[21] > searches[20]
    assert searches[-1] > searches[22]


def test_skin_must_exceed_one():
    with pytest.raises(ValueError, match="skin = 1.0"):
        VerletPairList(10, 16, skin=1.0)
