"""The batch's resume decision, each condition from both sides; the fingerprint; the journal."""

from __future__ import annotations

import os

import meshcurv
from meshcurv.scale.batch import SummaryJournal, _plan, fingerprint, read_summary


def _setup(tmp_path, size_delta=0, options="stamp"):
    inp, out = tmp_path / "a.off", tmp_path / "a.ply"
    inp.write_text("input")
    out.write_bytes(b"x" * 10)
    os.utime(inp, (1_000_000, 1_000_000))
    os.utime(out, (2_000_000, 2_000_000))  # the output is newer than its input
    row = {"output_bytes": 10 + size_delta, "options": options}
    return inp, out, {(str(inp), str(out)): row}


def test_a_recorded_up_to_date_output_is_skipped(tmp_path):
    inp, out, prev = _setup(tmp_path)
    assert _plan(inp, out, prev, "stamp", False, False) == "skip"
    assert _plan(inp, out, prev, "stamp", True, False) == "compute"  # force


def test_an_input_edited_after_its_output_is_computed_again(tmp_path):
    inp, out, prev = _setup(tmp_path)
    os.utime(inp, (3_000_000, 3_000_000))
    assert _plan(inp, out, prev, "stamp", False, False) == "compute"
    os.utime(inp, (2_000_000, 2_000_000))  # the same time as the output: still up to date
    assert _plan(inp, out, prev, "stamp", False, False) == "skip"


def test_an_output_made_with_other_options_is_computed_again(tmp_path):
    inp, out, prev = _setup(tmp_path, options="other")
    assert _plan(inp, out, prev, "stamp", False, False) == "compute"


def test_an_output_of_another_size_is_not_ours(tmp_path):
    inp, out, prev = _setup(tmp_path, size_delta=1)
    assert _plan(inp, out, prev, "stamp", False, False) == (
        f"{out} exists and is not an output this batch recorded as complete; pass "
        "--overwrite (overwrite=True) to replace it"
    )
    assert _plan(inp, out, prev, "stamp", False, True) == "compute"
    assert _plan(inp, out, {}, "stamp", False, True) == "compute"


def test_the_fingerprint_covers_the_settings_and_the_version(monkeypatch):
    a = fingerprint({"estimator": "jet"})
    assert a == fingerprint({"estimator": "jet"})
    assert a != fingerprint({"estimator": "lsq"})
    monkeypatch.setattr(meshcurv, "__version__", "0.0.0-other")
    assert a != fingerprint({"estimator": "jet"})


def test_the_journal_row_is_on_disk_before_the_journal_is_closed(tmp_path):
    known = {"path": "b.off", "output": "b.ply", "status": "skipped"}
    journal = SummaryJournal(tmp_path, [known])
    try:
        journal.add({"path": "a.off", "output": "a.ply", "status": "ok"})
        rows = read_summary(tmp_path / "summary.csv")  # read while the file is still open
    finally:
        journal.close()
    assert [(r["path"], r["status"]) for r in rows] == [("b.off", "skipped"), ("a.off", "ok")]
