"""Baselines run in ltlx's engine: LTL2Action (`ltl2action/`) and GCRL-LTL (`gcrl/`)."""
