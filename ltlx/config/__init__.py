"""Experiment configuration: frozen dataclasses, loaded strictly from the YAML registry in `experiments/`."""
