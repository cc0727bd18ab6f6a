"""Figures as pure functions: data in, matplotlib Figure out; `figures.save_figure` writes them."""
