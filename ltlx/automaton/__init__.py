"""Deterministic automata as plain data, with their semantically derived accepting/rejecting states."""
