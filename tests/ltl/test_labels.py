"""`LabelCodec`: names ↔ bool rows ↔ a vector env's info["label"], in every form ltlx meets."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ltlx.ltl.labels import LabelCodec

PROPS = ("blue", "green", "red", "yellow")
CODEC = LabelCodec(PROPS)

labels = st.frozensets(st.sampled_from(PROPS))
rows = st.lists(st.booleans(), min_size=len(PROPS), max_size=len(PROPS)).map(lambda v: np.array(v, dtype=bool))


@given(labels)
def test_names_survive_a_round_trip_through_a_row(names: frozenset[str]) -> None:
    row = CODEC.row(names)
    assert row.dtype == np.bool_ and row.shape == (len(PROPS),)
    assert [bool(v) for v in row] == [p in names for p in PROPS]
    assert CODEC.names(row) == names


@given(labels)
def test_a_bit_code_decodes_to_its_names(names: frozenset[str]) -> None:
    code = sum(1 << PROPS.index(p) for p in names)
    assert CODEC.decode(code) == names
    assert CODEC.decode(code | 1 << len(PROPS)) == names  # bits beyond the propositions name nothing


@given(rows)
def test_rows_survive_a_round_trip_through_names(row: np.ndarray) -> None:
    np.testing.assert_array_equal(CODEC.row(CODEC.names(row)), row)


@given(labels)
def test_read_takes_any_form_of_one_label(names: frozenset[str]) -> None:
    as_tuple = tuple(sorted(names))
    for form in (names, as_tuple, list(as_tuple), np.array(as_tuple, dtype=object), CODEC.row(names), [bool(v) for v in CODEC.row(names)]):
        assert CODEC.read(form) == names, form
    assert CODEC.read(None) == frozenset() and CODEC.read("red") == frozenset({"red"})


@given(st.lists(st.one_of(st.none(), labels), min_size=1, max_size=6))
def test_a_sync_vector_envs_tuples_become_the_matrix(per_env: list[frozenset[str] | None]) -> None:
    n = len(per_env)
    info = np.empty(n, dtype=object)  # gymnasium's SyncVectorEnv: one tuple (or None) per sub-env
    for i, names in enumerate(per_env):
        info[i] = None if names is None else tuple(sorted(names))
    matrix = CODEC.matrix(info, n)
    assert matrix.shape == (n, len(PROPS)) and matrix.dtype == np.bool_
    for i, names in enumerate(per_env):
        assert CODEC.names(matrix[i]) == (names or frozenset())


def test_rows_marked_absent_come_back_empty_and_bool_arrays_pass_through() -> None:
    info = np.empty(2, dtype=object)
    info[0], info[1] = ("red",), ("blue", "green")
    matrix = CODEC.matrix(info, 2, present=np.array([False, True]))
    assert CODEC.names(matrix[0]) == frozenset() and CODEC.names(matrix[1]) == {"blue", "green"}
    batched = np.array([[True, False, False, True], [False, False, False, False]])
    out = CODEC.matrix(batched, 2)
    np.testing.assert_array_equal(out, batched)
    out[0, 0] = False
    assert batched[0, 0], "the matrix is a copy, not a view of the env's array"


def test_malformed_labels_are_refused() -> None:
    with pytest.raises(KeyError, match="purple"):
        CODEC.row(["purple"])
    with pytest.raises(ValueError, match="4 entries"):
        CODEC.names(np.array([True, False]))
    with pytest.raises(ValueError, match="expected"):
        CODEC.matrix(np.zeros((3, 2), dtype=bool), 3)
