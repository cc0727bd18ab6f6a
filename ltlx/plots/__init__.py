"""Figures as pure functions: data in, matplotlib Figure out; the CLI saves them."""
