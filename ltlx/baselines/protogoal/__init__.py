"""Proto-goal RL (Bagaria & Schaul 2023) in ltlx's engine: a bandit high level over the explorer's goal manager."""
