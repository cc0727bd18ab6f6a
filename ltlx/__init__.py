"""ltlx: structured exploration in reinforcement learning by hypothesising co-safe LTL formulas."""

__version__ = "0.1.0"
