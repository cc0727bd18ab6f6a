"""`ltlx plot`: figures from eval CSVs and run folders; --taskgraph; one-line errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from ltlx.cli.app import main
from ltlx.eval.results_csv import EpisodeRow, EvalCsvWriter, curve_csv_path
from tests.cli.eval_registry import private_registry


@pytest.fixture
def registry(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    return private_registry(tmp_path, monkeypatch)


def _curve(run_dir: Path, suite: str, method: str, steps: list[int]) -> Path:
    path = curve_csv_path(run_dir, suite)
    with EvalCsvWriter(path) as w:
        for step in steps:
            for e in range(4):
                ok = e < step // 1000
                w.append(EpisodeRow(run_dir.name, method, 0, step, suite, f"t{e}", e, e, ok, False, 5, 0.9 if ok else 0.0))
    return path


def test_plot_a_run_folder_draws_the_figure_into_the_run(registry: Path, tmp_path: Path, capsys) -> None:
    run = tmp_path / "results" / "runs" / "toy-eval" / "toy__ltlx__seed0__x"
    _curve(run, "toy", "ltlx", [1000, 2000, 3000])
    assert main(["plot", str(run)]) == 0
    out = Path(capsys.readouterr().out.strip().splitlines()[-1])
    assert out == run / "figures" / "toy.png" and out.stat().st_size > 1000


def test_plot_several_csvs_as_svg(registry: Path, tmp_path: Path, capsys) -> None:
    a = _curve(tmp_path / "r1", "toy", "ltlx", [1000, 2000])
    b = _curve(tmp_path / "r2", "toy", "protogoal", [1000, 3000])
    assert main(["plot", str(a), str(b), "--metric", "success_rate", "--out", "fig.svg"]) == 0
    assert capsys.readouterr().out.strip().splitlines()[-1] == "fig.svg"
    svg = (tmp_path / "fig.svg").read_text()
    assert "<svg" in svg and "protogoal" in svg and "ltlx" in svg


def test_plot_minigrid_is_figure4_style(registry: Path, tmp_path: Path, capsys) -> None:
    csv = _curve(tmp_path / "r1", "minigrid-unlock", "ltlx", [1000, 2000])
    assert main(["plot", str(csv), "--out", "fig4.png"]) == 0
    assert (tmp_path / "fig4.png").stat().st_size > 1000


def test_taskgraph_reuses_the_compile_drawing(registry: Path, tmp_path: Path, capsys) -> None:
    assert main(["plot", "--taskgraph", "!y U (w & (!j U r))", "--env", "zones", "--out", "tg.png"]) == 0
    assert capsys.readouterr().out.strip() == "tg.png" and (tmp_path / "tg.png").stat().st_size > 1000


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["plot"], "give RUN_DIR or CSV arguments"),
        (["plot", "missing.csv"], "missing.csv: no such file or folder"),
        (["plot", "x.csv", "--metric", "reward"], "unknown metric 'reward'"),
        (["plot", "x.csv", "--out", "fig.gif"], "unsupported figure type"),
        (["plot", "--taskgraph", "F zz", "--env", "toy"], "unknown proposition zz"),
        (["plot", "x.csv"], "not an ltlx evaluation CSV"),
    ],
)
def test_bad_input_is_one_line(registry: Path, tmp_path: Path, capsys, argv: list[str], message: str) -> None:
    (tmp_path / "x.csv").write_text("a,b\n1,2\n")
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("error:") == 1 and message in err and "Traceback" not in err
