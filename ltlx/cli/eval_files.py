"""Reading evaluation CSVs for the commands that summarise them (`ltlx eval --compare`, `ltlx plot`)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from ltlx.cli.errors import CliError
from ltlx.eval.results_csv import EvalCsvError, find_eval_csvs, read_eval_csvs


def load_suite_rows(paths: list[Path], suite: str | None, suite_option: str) -> tuple[pd.DataFrame, str]:
    """The episode rows of one suite from run folders and/or CSV files, and the suite's name.

    `suite` None means: the only suite in the files (else an error naming `suite_option`, the flag
    that picks one).
    """
    files: list[Path] = []
    for p in paths:
        try:
            found = find_eval_csvs(p)
        except FileNotFoundError as err:
            raise CliError(str(err)) from None
        if not found:
            raise CliError(f"{p}: no evaluation CSV found (a run folder keeps its learning curves in eval/<suite>.csv)")
        files += found
    try:
        df = read_eval_csvs(files)
    except EvalCsvError as err:
        raise CliError(str(err)) from None
    suites = sorted(df["suite"].unique())
    if suite is None:
        if len(suites) != 1:
            raise CliError(f"the files hold suites {', '.join(suites) or 'none'}; pick one with {suite_option}")
        suite = suites[0]
    df = df[df["suite"] == suite]
    if df.empty:
        raise CliError(f"no rows of suite {suite!r} (the files hold: {', '.join(suites)})")
    return df, suite
