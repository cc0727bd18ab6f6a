"""Evaluation: run a `TaskPolicy` on a task suite, score it with eval's own automata, write tidy
per-episode CSVs, and aggregate them (curves, summaries, comparisons). See `ltlx eval`.

- `protocol`: the `TaskPolicy` contract every evaluated method implements.
- `evaluate`: `evaluate_suite(policy, suite, episodes=..., seed=...) -> list[EpisodeRow]`; co-safe
  tasks end on acceptance, infinite-horizon ones run to the horizon and count accepting visits.
- `results_csv`: the CSV schema and the crash-safe appender `EvalCsvWriter`.
- `stats` / `aggregate`: discounted return, intervals, bootstrap; curves and tables.
- `loaders` / `policies` / `zones_oracle`: run folders → policies by method; the random and oracle references.
- `reference`: published peer numbers from the registry's published/ CSVs.
"""
