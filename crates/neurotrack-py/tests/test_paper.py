"""`neurotrack.paper` writes the report under the CLI's output-folder rules."""

import json

import pytest

import neurotrack as nt
from conftest import run_cli


def test_paper_writes_the_report_and_refuses_foreign_folders(cli, tmp_path):
    out = tmp_path / "paper"
    got = nt.paper(out, duration=2.0)
    assert list(got["runs"]) == ["dnn-ism", "c30", "dnn-ism-as-printed", "ism",
                                 "dnn-ism-identifier", "ism-identifier-rho", "ism-bl"]
    assert (out / "report.html").exists() and (out / "fig6_error_norm.png").exists()
    written = json.loads((out / "metrics.json").read_text())
    assert isinstance(got["findings"], list) and got["findings"]
    # The CLI writes the same metrics for the same horizon.
    cli_out = tmp_path / "cli"
    proc = run_cli(cli, "paper", "--duration", "2", "--out", str(cli_out))
    assert proc.returncode == 0, proc.stderr
    assert json.loads((cli_out / "metrics.json").read_text()) == written
    # A folder holding someone else's file is refused (OutputError), unless force=True.
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    with pytest.raises(nt.OutputError) as e:
        nt.paper(foreign, duration=2.0)
    msg = run_cli(cli, "paper", "--duration", "2", "--out", str(foreign)).stderr.strip()
    # The CLI's message, in Python's terms.
    assert msg.replace("pass --force", "pass force=True") == "error: " + str(e.value)
    assert (foreign / "notes.txt").read_text() == "mine"
