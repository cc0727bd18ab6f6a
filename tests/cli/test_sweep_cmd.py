"""`ltlx sweep` end to end on the toy grid: a kill and a resume, a failing trial, one-line errors."""

from __future__ import annotations

import json
import shutil
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from ltlx.cli.app import main

pytestmark = pytest.mark.spot

TINY = ["--set", "env.num_envs=2", "--set", "explorer.log_every=200", "--set", "explorer.refresh_every=200",
        "--set", "explorer.lspi.warmup=200", "--set", "agent.learning_starts=100", "--set", "eval_episodes=2",
        "--set", "checkpoint_every=200"]  # fmt: skip
"""A toy run of a few seconds: two sub-envs, 2 evaluation episodes, a checkpoint every 200 steps."""

ENTRY = "from ltlx.cli.app import run; run()"


def _sweep_argv(out: Path, *extra: str) -> list[str]:
    return ["sweep", "toy", "--seeds", "0,1", "--steps", "400", *TINY, "--jobs", "1", "--out", str(out), "--reference-episodes", "1", *extra]


def _status(out: Path) -> pd.DataFrame:
    return pd.read_csv(out / "status.csv", keep_default_na=False).set_index("job")


def _wait_for(predicate: object, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            if predicate():  # type: ignore[operator]
                return
        except (OSError, KeyError, ValueError, pd.errors.EmptyDataError):
            pass
        time.sleep(0.1)
    pytest.fail(f"timed out waiting for {what}")


def _children_of(pid: int) -> list[int]:
    """Processes that a sweep with this pid started (their environment names it), Linux only."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if f"LTLX_SWEEP_PARENT={pid}".encode() in (entry / "environ").read_bytes().split(b"\0"):
                    found.append(int(entry.name))
            except OSError:
                continue
    return found


@pytest.mark.slow  # two trials trained twice over, killed in between: ~17 s
def test_a_killed_sweep_resumes_without_rerunning_what_finished(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "sweep"
    first = subprocess.Popen([sys.executable, "-c", ENTRY, *_sweep_argv(out, "-q")], cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        _wait_for(lambda: _status(out).loc["toy_seed0", "state"] == "finished", 120, "the first trial to finish")
        first.send_signal(signal.SIGKILL)  # the second trial is starting; no chance to clean up: the table is the last one written
    finally:
        first.kill()
        first.wait()
    if sys.platform.startswith("linux"):  # the running trial went down with the sweep (PR_SET_PDEATHSIG)
        _wait_for(lambda: not _children_of(first.pid), 15, "the sweep's jobs to end")
    finished = _status(out).loc["toy_seed0"]
    run0 = Path(finished["run"])
    metrics_before = ((run0 / "metrics.csv").stat().st_mtime_ns, (run0 / "metrics.csv").read_bytes())
    log0_before = (out / "logs" / "toy_seed0.log").read_text()

    monkeypatch.chdir(tmp_path)
    assert main([*_sweep_argv(out, "-q"), "--jobs", "2"]) == 0  # the same command resumes (--jobs may change)
    printed = capsys.readouterr().out.strip().splitlines()
    assert printed[-1] == str(out)

    status = _status(out)
    assert list(status.index) == ["toy_seed0", "toy_seed1", "reference:random", "reference:oracle"]
    assert (status["state"] == "finished").all() and (status["error"] == "").all()
    assert status.loc["toy_seed0", "attempts"] == 1  # not rerun: same log, same metrics file
    assert (out / "logs" / "toy_seed0.log").read_text() == log0_before
    assert ((run0 / "metrics.csv").stat().st_mtime_ns, (run0 / "metrics.csv").read_bytes()) == metrics_before
    # the trial the kill cut short ran again (resumed in its run folder if it had made one: the slow
    # test below kills trials after their first checkpoint)
    assert status.loc["toy_seed1", "attempts"] in (1, 2) and (status.loc[["toy_seed0", "toy_seed1"], "steps_done"] == 400).all()
    assert (status.loc[["toy_seed0", "toy_seed1"], "target_steps"] == 400).all()
    assert (status.loc[["toy_seed0", "toy_seed1"], "wall_s"] > 0).all()
    assert status.loc["reference:oracle", "last_success"] == 1.0
    run1 = Path(status.loc["toy_seed1", "run"])
    assert run1.parent == out / "trials" / "toy_seed1" / "runs" / "toy" and pd.read_csv(run1 / "metrics.csv")["step"].is_unique

    compare = pd.read_csv(out / "compare.csv").set_index("method")
    assert set(compare.index) == {"ltlx", "random", "oracle"}
    assert compare.loc["ltlx", "runs"] == 2 and compare.loc["ltlx", "budget"] == 400 and compare.loc["ltlx", "episodes"] == 4
    assert compare.loc["oracle", "success_rate"] == 1.0 and compare.loc["random", "evaluated_at"] == 0
    for name in ("curves/toy_seed0.csv", "curves/toy_seed1.csv", "toy.png", "random.csv", "oracle.csv", "goals/toy_seed0.csv"):
        assert (out / name).is_file(), name
    table = (out / "table.md").read_text().splitlines()
    assert table[0].startswith("| method | runs | env steps |") and table[2].startswith("| ltlx | 2 | 400 | 4 |")
    timing = pd.read_csv(out / "timing.csv")
    assert list(timing["trial"]) == ["toy_seed0", "toy_seed1"] and (timing["env_steps"] == 400).all()
    record = json.loads((out / "sweep.json").read_text())
    assert [t["id"] for t in record["trials"]] == ["toy_seed0", "toy_seed1"] and record["grid"]["seeds"] == [0, 1]


def test_a_failing_trial_is_reported_with_its_log_and_exit_code_1(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "sweep"
    damaged = out / "trials" / "toy_seed0" / "runs" / "toy" / "toy__ltlx__seed0__20260101T000000Z"
    damaged.mkdir(parents=True)
    (damaged / "config.resolved.yaml").write_text("total_steps: [not, a, number]\n")
    argv = ["sweep", "toy", "--seeds", "0", "--steps", "400", *TINY, "--out", str(out), "--reference-episodes", "0", "--final-episodes", "1", "--retries", "0", "-q"]
    assert main(argv) == 1
    captured = capsys.readouterr()
    assert captured.out.strip().splitlines()[-1] == str(out)
    status = _status(out)
    assert status.loc["toy_seed0", "state"] == "failed" and status.loc["toy_seed0", "attempts"] == 1
    assert status.loc["toy_seed0", "error"].startswith("exit code 2: error: ") and "config.resolved.yaml" in status.loc["toy_seed0", "error"]
    assert status.loc["final:toy_seed0", "state"] == "skipped"
    assert f"toy_seed0 failed after 1 attempt(s); the end of {out / 'logs' / 'toy_seed0.log'}:" in captured.err
    assert "    [" in captured.err and "attempt 1: $ ltlx train --resume" in captured.err  # the log's tail
    assert not (out / "compare.csv").exists()  # nothing finished, nothing to compare


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["sweep", "toy", "nope"], "unknown experiment 'nope' (known: "),
        (["sweep"], "name at least one EXPERIMENT"),
        (["sweep", "toy", "--seeds", "4-0"], "--seeds '4-0': range '4-0' runs backwards; write 0-4"),
        (["sweep", "toy", "--seeds", "0,x"], "--seeds '0,x': 'x' is not a seed or a range"),
        (["sweep", "toy", "--set", "agent.batch_size"], "expected KEY=VALUE or KEY=V1,V2,..."),
        (["sweep", "toy", "--set", "seed=1,2"], "the sweep sets seed itself; use --seeds"),
        (["sweep", "toy", "--set", "agent.batch_size=64,big"], "trial toy_agent.batch_size=big_seed0: "),
        (["sweep", "toy", "toy-ltl2action", "--set", "agent.batch_size=64"], "trial toy-ltl2action_seed0: "),
        (["sweep", "toy", "--preset", "fast"], "trial toy_seed0: experiment 'toy' has no preset 'fast'"),
        (["sweep", "toy", "--backend", "ray", "--address", "127.0.0.1:1"], "cannot reach the Ray cluster at 127.0.0.1:1"),
        (["sweep", "toy", "--backend", "ray", "--address", "no-port"], "expected HOST:PORT, ray://HOST[:PORT] or auto"),
        (["sweep", "toy", "--address", "127.0.0.1:1"], "--address names a Ray cluster; add --backend ray"),
    ],
)
def test_bad_input_is_one_line_and_exit_code_2(tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], message: str) -> None:
    code = main([*argv, "--out", str(tmp_path / "sweep"), "-q"])
    err = capsys.readouterr().err
    assert code == 2 and message in err and "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "sweep" / "sweep.json").exists()  # refused before anything is recorded


def test_the_ray_backend_without_ray_installed_says_how_to_get_it(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` now fails as it does without the extra
    assert main(["sweep", "toy", "--backend", "ray", "--out", str(tmp_path / "sweep"), "-q"]) == 2
    assert capsys.readouterr().err.strip() == "error: --backend ray needs Ray: pip install 'ltlx[ray]' (or pip install ray)"


def test_another_grid_into_the_same_folder_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "sweep"
    out.mkdir()
    (out / "sweep.json").write_text(json.dumps({
        "format": 1, "command": "ltlx sweep toy --seeds 0,1", "runs": str((out / "trials").resolve()), "trials": [],
        "grid": {"experiments": ["toy"], "seeds": [0, 1], "set": {}, "preset": None, "device": None, "steps": None},
    }))  # fmt: skip
    assert main(["sweep", "toy", "--seeds", "0-2", "--out", str(out), "-q"]) == 2
    err = capsys.readouterr().err
    assert err.strip() == (
        f"error: {out} holds another sweep: its seeds is 0,1, not 0,1,2; rerun its own command (ltlx sweep toy --seeds 0,1) or use another --out"
    )


def test_sweep_help_explains_with_examples_and_imports_no_heavy_library() -> None:
    from test_cli_import_cost import _heavy_after

    assert _heavy_after("sweep", "--help") == []
    done = subprocess.run([sys.executable, "-c", ENTRY, "sweep", "--help"], capture_output=True, text=True, check=True, env={**os.environ, "COLUMNS": "200"})
    for text in ("--seeds 0-4", "--backend ray --address", "--retries", "--final-episodes", "Resume", "status.csv", "compare.csv"):
        assert text in done.stdout, text


def _run_dir(out: Path, trial: str) -> Path | None:
    found = sorted((out / "trials" / trial / "runs" / "toy").glob("*/checkpoint.pt"))
    return found[-1].parent if found else None


@pytest.mark.slow
def test_a_killed_trial_is_resumed_by_a_retry_and_sigterm_stops_the_sweep_cleanly(tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    argv = [sys.executable, "-c", ENTRY, *_sweep_argv(out, "--retries", "1", "--reference-episodes", "0")]
    sweep = subprocess.Popen(argv, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # the first trial's process dies mid-run (as if the OOM killer took it): the sweep resumes it
        _wait_for(lambda: _run_dir(out, "toy_seed0") is not None, 120, "the first trial's first checkpoint")
        run0 = _run_dir(out, "toy_seed0")
        assert run0 is not None
        _wait_for(lambda: (run0 / ".lock").read_text().strip(), 30, "the trial's run lock")
        os.kill(int((run0 / ".lock").read_text().strip()), signal.SIGKILL)
        _wait_for(lambda: _status(out).loc["toy_seed0", "state"] == "finished", 120, "the retried trial to finish")
        # then the sweep itself is stopped while the second trial runs
        _wait_for(lambda: _run_dir(out, "toy_seed1") is not None, 120, "the second trial's first checkpoint")
        sweep.send_signal(signal.SIGTERM)
        _, err = sweep.communicate(timeout=60)
    finally:
        sweep.kill()
        sweep.wait()
    assert sweep.returncode == 130 and err.strip().splitlines()[-1] == f"error: interrupted; the same command resumes the sweep in {out}"
    status = _status(out)
    assert status.loc["toy_seed0", "state"] == "finished" and status.loc["toy_seed0", "attempts"] == 2
    assert "failed (exit code -9" in err and "retry 1 of 1" in err
    log0 = (out / "logs" / "toy_seed0.log").read_text()
    assert f"attempt 2: $ ltlx train --resume {run0} -q" in log0
    assert pd.read_csv(run0 / "metrics.csv")["step"].is_unique and pd.read_csv(run0 / "metrics.csv")["step"].iloc[-1] == 400
    assert status.loc["toy_seed1", "state"] == "interrupted"

    rerun = subprocess.run(argv, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    status = _status(out)
    assert (status["state"] == "finished").all() and status.loc["toy_seed0", "attempts"] == 2 and status.loc["toy_seed1", "attempts"] == 2
    assert pd.read_csv(out / "compare.csv").set_index("method").loc["ltlx", "runs"] == 2


def test_a_second_sweep_into_a_busy_folder_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from ltlx.train.run_lock import RunLock

    out = tmp_path / "sweep"
    out.mkdir()
    with RunLock(out):  # as a running sweep holds it
        assert main(["sweep", "toy", "--steps", "400", "--out", str(out), "-q"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {out} is being written by another process (pid {os.getpid()})") and len(err.strip().splitlines()) == 1
    assert not (out / "sweep.json").exists()


def test_a_committed_sweep_on_a_machine_without_its_trials_keeps_what_finished(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    argv = ["sweep", "toy", "--seeds", "0", "--steps", "400", *TINY, "--jobs", "1", "--reference-episodes", "1", "--final-episodes", "1", "-q"]
    here = tmp_path / "here"
    assert main([*argv, "--out", str(here)]) == 0
    run = Path(_status(here).loc["toy_seed0", "run"])
    archived = here / "archive" / "toy_seed0" / "runs" / "toy" / run.name
    assert sorted(p.name for p in archived.iterdir()) == ["config.resolved.yaml", "eval", "metrics.csv", "run.json"]
    assert (archived / "metrics.csv").read_bytes() == (run / "metrics.csv").read_bytes()
    assert (archived / "eval" / "toy.csv").read_bytes() == (run / "eval" / "toy.csv").read_bytes()

    # What git keeps of the sweep (everything but trials/), on another machine: the same command
    # trains nothing and evaluates nothing again, and compares the archived trial as before.
    there = tmp_path / "there"
    shutil.copytree(here, there, ignore=shutil.ignore_patterns("trials"))
    # There, an interrupted attempt of the same trial (half its budget, no checkpoint) lies beside
    # the pulled archive: the archive is the trial's result, and the stale run is not archived.
    stale = there / "trials" / "toy_seed0" / "runs" / "toy" / "toy__ltlx__seed0__20990101T000000Z"
    shutil.copytree(archived, stale)
    metrics = (stale / "metrics.csv").read_text().splitlines()
    (stale / "metrics.csv").write_text("\n".join(metrics[: len(metrics) // 2]) + "\n")
    capsys.readouterr()
    assert main([*argv, "--out", str(there)]) == 0
    assert sorted(p.name for p in (there / "archive" / "toy_seed0" / "runs" / "toy").iterdir()) == [run.name]
    shutil.rmtree(there / "trials")
    status = _status(there)
    assert (status["state"] == "finished").all() and status.loc["toy_seed0", "attempts"] == 1
    assert not (there / "trials").exists()
    assert Path(status.loc["toy_seed0", "run"]) == there / "archive" / "toy_seed0" / "runs" / "toy" / run.name
    before, after = (pd.read_csv(d / "compare_final.csv").set_index("method") for d in (here, there))
    pd.testing.assert_frame_equal(before, after)
    assert after.loc["ltlx", "runs"] == 1 and (there / "timing.csv").read_text() == (here / "timing.csv").read_text()

    # A larger budget cannot resume an archive (no checkpoint): the trial trains anew to it.
    assert main(["sweep", "toy", "--seeds", "0", "--steps", "600", *TINY, "--jobs", "1", "--reference-episodes", "1", "-q", "--out", str(there)]) == 0
    fresh = Path(_status(there).loc["toy_seed0", "run"])
    assert fresh.parent == there / "trials" / "toy_seed0" / "runs" / "toy" and pd.read_csv(fresh / "metrics.csv")["step"].iloc[-1] == 600


def test_the_log_progress_never_counts_backwards_when_a_trial_resumes_from_an_older_checkpoint() -> None:
    import io
    import re

    from rich.console import Console

    from ltlx.cli.sweep_cmd import _PlainView
    from ltlx.sweep.status import INTERRUPTED, RUNNING, TRAIN, JobStatus

    log = io.StringIO()
    console = Console(file=log, force_terminal=False)

    def trial(steps: int, state: str) -> JobStatus:
        return JobStatus(job="a_seed1", kind=TRAIN, state=state, steps_done=steps, target_steps=300)

    finished = JobStatus(job="a_seed0", kind=TRAIN, state="finished", steps_done=300, target_steps=300)
    with _PlainView(console, [finished, trial(90, INTERRUPTED)]) as view:
        view.tick([finished, trial(50, RUNNING)])  # resumed from its checkpoint at 50
        view.tick([finished, trial(80, RUNNING)])
    lines = log.getvalue().strip().splitlines()
    first, last = lines[0], lines[-1]
    assert first.startswith("sweep: 390/600 steps")
    assert last.startswith("sweep: 420/600 steps"), last  # 390 before, plus the 30 steps trained since the resume
    assert all(not re.search(r"\| -[\d,.]+ steps/s", line) for line in lines)
