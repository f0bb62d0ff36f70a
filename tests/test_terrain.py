import math

import numpy as np
import pytest

from biped_slope_env.terrain import SLOPE_SETS, Terrain, parse_terrain, sample_terrain, slope_set


def test_height_is_continuous_and_angles_match():
    t = Terrain([(0.22, 7.18), (0.8, -5.0)])
    for x in t.breakpoints:
        assert t.height(x - 1e-9) == pytest.approx(t.height(x + 1e-9), abs=1e-8)
    assert t.height(0.1) == 0.0
    assert t.height(0.5) == pytest.approx(0.28 * math.tan(math.radians(7.18)))
    assert t.angle_deg(0.5) == 7.18 and t.angle_deg(1.0) == -5.0 and t.angle_deg(0.0) == 0.0


def test_boxes_put_their_top_faces_on_the_surface():
    t = Terrain([(0.22, 7.18), (0.8, -12.0)])
    for cx, cz, half, a in t.boxes(0.1):
        nx, nz = -math.sin(a), math.cos(a)
        tx, tz = math.cos(a), math.sin(a)
        for s in (-0.9, 0.0, 0.9):  # points on the top face
            x = cx + 0.05 * nx + s * half * tx
            z = cz + 0.05 * nz + s * half * tz
            if -2.9 < x < 29:
                assert z == pytest.approx(t.height(x), abs=1e-9)


@pytest.mark.parametrize("segments, message", [
    ([(0.5, 5.0), (0.3, 2.0)], "strictly increasing"),
    ([(0.3, 50.0)], "supported range"),
    ([("a", 1.0)], "pair of numbers"),
    ([(0.05, 5.0)], "behind the robot"),
    ([(0.3, float("nan"))], "finite"),
    (5, "list of"),
])
def test_bad_terrain_is_a_clear_error(segments, message):
    with pytest.raises(ValueError, match=message):
        Terrain(segments)


def test_named_sets_parse_and_sampling():
    assert {"flat", "paper", "uphill", "downhill", "mixed", "steep"} <= set(SLOPE_SETS)
    assert slope_set("paper")[0].segments == ((0.22, 7.18),)
    with pytest.raises(ValueError, match="unknown slope set"):
        slope_set("nope")
    assert parse_terrain("0.3:9.5,1.1:-4").segments == ((0.3, 9.5), (1.1, -4.0))
    with pytest.raises(ValueError, match="x_start_m:angle_deg"):
        parse_terrain("0.3-9")
    rng = np.random.default_rng(0)
    for _ in range(50):
        t = sample_terrain(rng)
        assert 1 <= len(t.segments) <= 2
        assert all(abs(a) <= 15 for _, a in t.segments)
