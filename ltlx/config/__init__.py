"""Experiment configuration: frozen dataclasses, loaded strictly from the YAML registry (`ltlx/registry/`, plus the user's `experiments/`)."""
