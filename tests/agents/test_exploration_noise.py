import numpy as np
import pytest
import torch

from ltlx.agents.config import SACConfig
from ltlx.agents.sac import make_sac
from ltlx.agents.exploration_noise import ColoredNoise, colored_noise


def lag1_correlation(x: np.ndarray) -> float:
    return float(np.corrcoef(x[..., :-1].ravel(), x[..., 1:].ravel())[0, 1])


@pytest.mark.parametrize("length", [500, 501])
def test_colored_noise_is_standard_normal_per_step(length):
    for beta in (0.0, 1.0, 2.0):
        x = colored_noise(beta, (3000,), length, np.random.default_rng(0))
        assert x.shape == (3000, length) and x.dtype == np.float32
        # every step's marginal (across independent sequences) is N(0, 1)
        assert abs(x.mean()) < 0.05
        assert abs(x.var(axis=0).mean() - 1.0) < 0.05


def test_correlation_in_time_grows_with_beta():
    rng = np.random.default_rng(1)
    white, pink, red = (lag1_correlation(colored_noise(b, (500,), 1000, rng)) for b in (0.0, 1.0, 2.0))
    assert abs(white) < 0.02
    assert 0.6 < pink < 0.9
    assert red > 0.98


def test_white_noise_spectrum_is_flat_and_pink_falls_as_one_over_f():
    x = colored_noise(1.0, (2000,), 1024, np.random.default_rng(2)).astype(np.float64)
    power = (np.abs(np.fft.rfft(x, axis=-1)) ** 2).mean(axis=0)
    # 1 / f: doubling the frequency halves the power (checked between two octaves)
    ratio = power[8:16].mean() / power[16:32].mean()
    assert 1.6 < ratio < 2.6
    w = colored_noise(0.0, (2000,), 1024, np.random.default_rng(2)).astype(np.float64)
    wpower = (np.abs(np.fft.rfft(w, axis=-1)) ** 2).mean(axis=0)
    assert 0.8 < wpower[8:16].mean() / wpower[16:32].mean() < 1.25


def test_stream_is_seeded_and_redraws_after_length():
    a = ColoredNoise(1.0, 4, 2, 10, np.random.default_rng(3))
    b = ColoredNoise(1.0, 4, 2, 10, np.random.default_rng(3))
    xs = np.stack([a.sample() for _ in range(25)])
    ys = np.stack([b.sample() for _ in range(25)])
    assert xs.shape == (25, 4, 2)
    np.testing.assert_array_equal(xs, ys)
    assert not np.allclose(xs[:10], xs[10:20])  # a new sequence after 10 steps


def test_bad_arguments_are_rejected():
    with pytest.raises(ValueError):
        ColoredNoise(-1.0, 2, 2, 10, np.random.default_rng(0))
    with pytest.raises(ValueError):
        colored_noise(1.0, (2,), 1, np.random.default_rng(0))


def test_sac_act_uses_the_given_noise():
    torch.manual_seed(0)
    agent = make_sac(5, 3, 2, SACConfig())
    obs, goal = np.random.default_rng(0).standard_normal((4, 5)).astype(np.float32), np.zeros((4, 3), np.float32)
    mean_action = agent.act(obs, goal, explore=False, step=0)
    # ε = 0 gives the mean action; the same ε gives the same action; another ε another one
    np.testing.assert_allclose(agent.act(obs, goal, explore=True, step=0, noise=np.zeros((4, 2))), mean_action, atol=1e-6)
    eps = np.ones((4, 2), np.float32)
    first = agent.act(obs, goal, explore=True, step=0, noise=eps)
    np.testing.assert_array_equal(first, agent.act(obs, goal, explore=True, step=0, noise=eps))
    assert (first > mean_action).all()  # tanh is increasing and σ > 0

