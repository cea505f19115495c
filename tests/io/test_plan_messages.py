"""The output planner's refusal, pinned to its message for one taken output and for two."""

from __future__ import annotations

import pytest

from meshcurv.io.plan import OutputPlanError, plan_outputs


def _refusal(tmp_path, taken):
    for n in ("a", "b", "c"):
        (tmp_path / f"{n}.off").write_text("x")
    out = tmp_path / "out"
    out.mkdir()
    for n in taken:
        (out / f"{n}.ply").write_text("x")
    inputs = [tmp_path / f"{n}.off" for n in ("a", "b", "c")]
    with pytest.raises(OutputPlanError) as err:
        plan_outputs(inputs, f"{out}/")
    return str(err.value).replace(str(tmp_path), "D")


def test_one_taken_output_is_named_alone(tmp_path):
    assert _refusal(tmp_path, ["a"]) == (
        "D/out/a.ply exists; pass --overwrite (overwrite=True) to replace it, or choose "
        "another name"
    )


def test_two_taken_outputs_name_the_first_and_count_the_rest(tmp_path):
    assert _refusal(tmp_path, ["a", "b"]) == (
        "D/out/a.ply exists; pass --overwrite (overwrite=True) to replace it, or choose another "
        "name (and 1 more output(s) with a problem)"
    )
