"""Automata as plain data, with their semantically derived accepting/rejecting states: deterministic
ones for co-safe formulas, deterministic or limit-deterministic Büchi ones for infinite-horizon formulas
(`ldba`), and the accepting-visit score of a trace (`runs`)."""
