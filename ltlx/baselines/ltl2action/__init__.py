"""LTL2Action (Vaezipoor et al., ICML 2021) re-implemented in plain PyTorch; spec baselines.md §3."""
