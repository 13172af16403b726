"""Exact polygon primitives behind map validation."""
from __future__ import annotations

import pytest
from hypothesis import given, strategies as st

from skills import geometry as pg

coord = st.floats(0, 10, allow_nan=False).map(lambda v: round(v, 2))


def _box(x0, y0, w, h):
    return ((x0, y0), (x0 + w, y0), (x0 + w, y0 + h), (x0, y0 + h))


@given(coord, coord, coord, coord, coord, coord, coord, coord)
def test_overlap_of_boxes_is_exact(ax, ay, aw, ah, bx, by, bw, bh):
    aw, ah, bw, bh = aw + 0.1, ah + 0.1, bw + 0.1, bh + 0.1
    a, b = _box(ax, ay, aw, ah), _box(bx, by, bw, bh)
    ix = max(0.0, min(ax + aw, bx + bw) - max(ax, bx))
    iy = max(0.0, min(ay + ah, by + bh) - max(ay, by))
    assert pg.overlap_area(a, b) == pytest.approx(ix * iy, abs=1e-9)


def test_overlap_with_a_non_convex_room():
    ell = pg.normalise([(0, 0), (4, 0), (4, 1), (1, 1), (1, 4), (0, 4)])
    assert pg.area(ell) == pytest.approx(7.0)
    assert pg.overlap_area(ell, _box(0.5, 0.5, 3, 3)) == pytest.approx(0.5 * 3 + 0.5 * 2.5)
    assert not pg.polygon_inside(_box(0.5, 0.5, 3, 3), ell)
    assert pg.polygon_inside(_box(0.2, 2, 0.5, 1.5), ell)


def test_point_tests_and_boundary():
    sq = _box(0, 0, 2, 2)
    assert pg.contains_point(sq, (2.0, 1.0)) and not pg.strictly_inside(sq, (2.5, 1.0))
    assert pg.segment_on_boundary(sq, (2, 0.5), (2, 1.5))
    assert not pg.segment_on_boundary(sq, (1, 0.5), (1, 1.5))
