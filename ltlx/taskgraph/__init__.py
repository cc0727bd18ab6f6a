"""Task graphs (Definition 1, Algorithm 1): automaton edges as reach/maintain goals, and planning —
paths to goal nodes for co-safe tasks, lassos through accepting cycles for infinite-horizon ones."""
