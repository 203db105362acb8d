"""The fast cue-noise path: block-drawn normals and scalar 2-D rays agree with the numpy path."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hri.cues import NormalStream, angle_between, noisy_direction, noisy_ray_2d, ray_to


@pytest.mark.parametrize("block", [1, 7, 256])
def test_normal_stream_gives_the_scalar_draws_of_its_generator(block):
    seed = 4
    print("seed", seed)
    stream = NormalStream(np.random.default_rng(seed), block=block)
    ref = np.random.default_rng(seed)
    ours = [stream() for _ in range(600)]  # crosses block boundaries for every block size
    assert ours == [ref.normal(0.0, 1.0) for _ in range(600)]
    assert all(type(z) is float for z in ours)


def test_normal_stream_advances_its_generator_a_block_at_a_time():
    rng = np.random.default_rng(0)
    stream = NormalStream(rng, block=10)
    stream()
    after_first = rng.bit_generator.state
    for _ in range(9):
        stream()
    assert rng.bit_generator.state == after_first  # the other 9 came from the block
    stream()
    assert rng.bit_generator.state != after_first


def test_noisy_ray_2d_is_the_numpy_ray_rotated_by_the_angle():
    rng = np.random.default_rng(1)
    for _ in range(200):
        o, t = rng.uniform(-5, 5, 2), rng.uniform(-5, 5, 2)
        angle = rng.normal() * 0.7
        d = np.array(noisy_ray_2d(tuple(o), tuple(t), angle))
        true = ray_to(o, t)
        assert np.linalg.norm(d) == pytest.approx(1.0, abs=1e-12)
        assert angle_between(d, true) == pytest.approx(abs(angle), abs=1e-7)
        # the same rotation noisy_direction applies for a draw z with z * sigma == angle
        z_rng = _ConstantNormal(angle)
        assert np.allclose(d, noisy_direction(true, 1.0, z_rng), atol=1e-12)
        # counter-clockwise for a positive angle (y up in the maths, as in noisy_direction)
        cross = true[0] * d[1] - true[1] * d[0]
        assert math.copysign(1.0, cross) == math.copysign(1.0, angle) or abs(angle) < 1e-12


def test_noisy_ray_2d_needs_distinct_origin_and_target():
    with pytest.raises(ValueError, match="distinct origin and target"):
        noisy_ray_2d((1.0, 2.0), (1.0, 2.0), 0.1)


class _ConstantNormal:
    """A stand-in generator whose normal draw is a given value."""

    def __init__(self, z: float) -> None:
        self.z = z

    def normal(self, loc=0.0, scale=1.0):
        return loc + scale * self.z
