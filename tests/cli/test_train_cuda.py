"""`--device cuda` end to end: train and evaluate on a GPU (runs only where CUDA is present)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
import torch

from ltlx.cli.app import main
from ltlx.train.checkpoint import load_checkpoint

pytestmark = [pytest.mark.spot, pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA device")]


@pytest.mark.parametrize(
    ("experiment", "suite", "extra"),
    [
        # the paper's RGB observations and the CNN (with its tile-sized patch stem)
        ("minigrid", "minigrid-unlock", ["--set", "env.kwargs.observation=rgb", "--set", "agent.dqn.encoder=cnn", "--set", "agent.dqn.cnn_patch=8"]),
        ("zones", "avoidance", ["--set", "env.num_envs=4"]),
    ],
)
def test_train_and_eval_on_cuda(tmp_path: Path, capsys: pytest.CaptureFixture[str], experiment: str, suite: str, extra: list[str]) -> None:
    code = main(["train", experiment, "--preset", "quick", "--steps", "3000", "--device", "cuda", "--set", "checkpoint_every=1500",
                 "--set", "eval_every=1500", "--set", "agent.learning_starts=500", "--results", str(tmp_path), "-q", *extra])  # fmt: skip
    assert code == 0
    run = Path(capsys.readouterr().out.strip().splitlines()[-1])
    metrics = pd.read_csv(run / "metrics.csv")
    assert metrics["step"].iloc[-1] == 3000
    losses = [c for c in metrics.columns if c.startswith("losses/")]
    assert losses and metrics[losses].iloc[-1].notna().all()  # updates ran on the GPU
    assert load_checkpoint(run / "checkpoint.pt", "cpu")  # a GPU run's checkpoint reads back on a CPU machine
    code = main(["eval", "--tasks", suite, "--run", str(run), "--episodes", "1", "--device", "cuda", "--results", str(tmp_path)])
    out = capsys.readouterr()
    assert code == 0, out.err
    evaluated = list((run / "eval").glob("*.step3000.csv"))
    assert evaluated and len(pd.read_csv(evaluated[0])) > 0
