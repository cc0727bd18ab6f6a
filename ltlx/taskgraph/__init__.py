"""Task graphs (Definition 1, Algorithm 1): automaton edges as reach/maintain goals, and planning."""
