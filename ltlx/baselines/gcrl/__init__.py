"""GCRL-LTL (Qiu, Mao, Zhu, NeurIPS 2023) in ltlx's engine; spec baselines.md §2."""
