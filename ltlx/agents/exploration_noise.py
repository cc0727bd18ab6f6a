"""Temporally correlated exploration noise for SAC's squashed Gaussian (ZoneEnv).

SAC explores by sampling a = tanh(μ + σ ε) with ε ~ N(0, I) drawn afresh every step. On ZoneEnv
that white noise does almost nothing: the thrust saturates at |a0| ≥ 0.05 (zoneenv.md §1.5), so a
sign that flips every 20 ms averages to no force and the robot jitters in place (uniformly random
actions spent 0 % of steps in a zone). Colored noise (Eberhard et al., "Pink Noise Is All You
Need", ICLR 2023) keeps each ε marginally N(0, 1) but correlates it in time with a power spectrum
∝ 1 / f^β: β = 0 is white noise, β = 1 pink, β = 2 red (close to a random walk). Only how ε is
drawn changes; the policy, its log-density and the losses are SAC's as they are.
"""

from __future__ import annotations

import numpy as np


def colored_noise(beta: float, shape: tuple[int, ...], length: int, rng: np.random.Generator) -> np.ndarray:
    """Sequences of `length` steps along a new last axis, each marginally N(0, 1), spectrum ∝ 1 / f^β.

    Built in the frequency domain: white complex Gaussian coefficients are scaled by f^(-β/2) and
    transformed back. Frequencies below 1 / length are cut (the sequence cannot hold them), so the
    zero-frequency term gets the lowest frequency's scale rather than an infinite one.
    """
    if length < 2:
        raise ValueError(f"length must be at least 2, got {length}")
    freqs = np.fft.rfftfreq(length)
    freqs[0] = freqs[1]
    scale = freqs ** (-beta / 2.0)
    # The Nyquist term (even length) and the zero-frequency term are real for a real signal.
    real_only = np.zeros(freqs.shape, dtype=bool)
    real_only[0] = True
    if length % 2 == 0:
        real_only[-1] = True
    coeffs = rng.standard_normal((*shape, freqs.size)) + 1j * np.where(real_only, 0.0, rng.standard_normal((*shape, freqs.size)))
    # Variance of the resulting signal per step, so that it can be normalised to exactly 1.
    weights = np.where(real_only, 1.0, 4.0) * scale**2
    std = np.sqrt(weights.sum()) / length
    return (np.fft.irfft(coeffs * scale, n=length, axis=-1) / std).astype(np.float32)


class ColoredNoise:
    """A stream of ε for `num_envs` × `action_dim` actions: sequences of `length` steps, redrawn when used up.

    β = 0 reproduces SAC's white noise (through the same code path, for a like-for-like comparison).
    The stream owns its generator, seeded by the caller (the training loop seeds it per chunk from
    its own RNG, so checkpoints need not store the stream).
    """

    def __init__(self, beta: float, num_envs: int, action_dim: int, length: int, rng: np.random.Generator) -> None:
        if beta < 0:
            raise ValueError(f"beta must be >= 0, got {beta}")
        self.beta, self.length, self.rng = beta, length, rng
        self.shape = (num_envs, action_dim)
        self._sequences = colored_noise(beta, self.shape, length, rng)
        self._t = 0

    def sample(self) -> np.ndarray:
        """ε for the next step, float32 (num_envs, action_dim)."""
        if self._t == self.length:
            self._sequences = colored_noise(self.beta, self.shape, self.length, self.rng)
            self._t = 0
        eps = self._sequences[..., self._t]
        self._t += 1
        return eps
