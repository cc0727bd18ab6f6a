"""Bad formulas through `ltlx compile`: each is one clean error, never a traceback or a blow-up."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.fuzz.harness import assert_clean_error, run_cli, run_cli_capped

pytestmark = pytest.mark.spot

BAD_FORMULAS = [
    ("a b", "cannot parse"),
    ('""', "empty proposition"),
    ("(" * 500 + "a", "cannot parse"),
    ("X " * 300 + "a", "nests deeper"),
    ("a & " * 2500 + "a", "characters"),
    ("G(a U (!b & F(a W b)))", "neither deterministic nor limit-deterministic"),
    ("{a;b}", "PSL"),
    ("a\x00b", None),
    ("F [red] & [/bold]", "cannot parse"),
]


@pytest.mark.parametrize(("text", "mentions"), BAD_FORMULAS)
def test_bad_formula_is_one_clean_error(text: str, mentions: str | None, capsys: pytest.CaptureFixture[str]) -> None:
    assert_clean_error(run_cli(["compile", text], capsys), mentions=mentions)


# Inputs that once made Spot print a gigabyte-long error caret (its lexer mislocates `F []` in
# trailing garbage) or translate without end; run capped, in a child, so a regression fails the
# test instead of the machine.
BLOW_UPS = [
    ("a G[1..2] X ^ F [] 1", "cannot parse"),
    ("a b F [] 1 c d e", "cannot parse"),
    ("a b X[] 1", "cannot parse"),
    (" & ".join(f"F p{i}" for i in range(14)), "budget"),
]


@pytest.mark.parametrize(("text", "mentions"), BLOW_UPS)
def test_former_blow_ups_end_in_a_clean_error_within_the_caps(text: str, mentions: str) -> None:
    assert_clean_error(run_cli_capped(["compile", "--time-limit", "3", text], memory_mb=2048, timeout=60), mentions=mentions)


def test_state_budget_is_a_per_formula_error(capsys: pytest.CaptureFixture[str]) -> None:
    result = run_cli(["compile", "--max-states", "3", "F a & F b"], capsys)
    assert_clean_error(result, mentions="automaton states")


def test_a_bad_line_does_not_stop_a_batch(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    batch = tmp_path / "batch.ltl"
    batch.write_text('F a\n""\n' + "X " * 300 + "p\na b F [] 1\nF b\n")
    result = run_cli(["compile", "-f", str(batch), "--format", "jsonl"], capsys)
    assert result.code == 2 and "Traceback" not in result.err
    lines = result.out.splitlines()
    assert len(lines) == 5 and '"error"' not in lines[0] and '"error"' not in lines[4]
    assert sum('"error"' in line for line in lines) == 3


def test_markup_in_propositions_is_printed_verbatim(capsys: pytest.CaptureFixture[str]) -> None:
    result = run_cli(["compile", 'F "[red]" & F "[/bold]"'], capsys)
    assert result.code == 0, result.err
    assert "propositions: [/bold], [red]" in result.out


def test_dollar_in_a_proposition_draws(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "g.png"
    result = run_cli(["compile", 'F "$x^$"', "--out", str(out)], capsys)
    assert result.code == 0, result.err
    assert out.stat().st_size > 0 and not list(tmp_path.glob("*.tmp*"))


def test_non_utf8_file_is_one_error(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    batch = tmp_path / "latin1.ltl"
    batch.write_bytes(b"F a\nF \xe9t\xe9\n")
    assert_clean_error(run_cli(["compile", "-f", str(batch)], capsys), mentions="latin1.ltl:2: not UTF-8")


def test_non_utf8_argument_is_one_error(capsys: pytest.CaptureFixture[str]) -> None:
    arg = b"F \xff".decode("utf-8", "surrogateescape")
    assert_clean_error(run_cli(["compile", arg], capsys), mentions="not valid UTF-8 (byte 0xff")


_TOKENS = st.sampled_from(
    ["a", "b", "p0", '"x y"', '""', "!", "&", "|", "->", "<->", "xor", "^", "X", "F", "G", "U", "R", "W", "M",
     "[]", "<>", "(", ")", "[", "]", "{", "}", ";", "[*]", "G[1..2]", "X[!]", "true", "1", "0", "$", "[red]", "\\"]
)  # fmt: skip


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=st.lists(_TOKENS, min_size=1, max_size=12).map(" ".join))
def test_random_token_soup_exits_cleanly(text: str, capsys: pytest.CaptureFixture[str]) -> None:
    result = run_cli(["compile", "--format", "json", "--time-limit", "5", text], capsys)
    assert "Traceback" not in result.err
    if result.code == 0:
        assert result.out.startswith("{")
    else:
        assert_clean_error(result)


@pytest.mark.parametrize("text", ["& a xor", '"xor" & a'])
def test_text_spot_cannot_read_back_is_a_syntax_error(text: str, capsys: pytest.CaptureFixture[str]) -> None:
    # Spot prints a proposition named xor unquoted and cannot parse its own printing.
    assert_clean_error(run_cli(["compile", text], capsys), mentions="cannot read back")
