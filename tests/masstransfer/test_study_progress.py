"""granflow masstransfer study reports its progress as plain lines off a terminal."""
import logging

from granflow.masstransfer.particle_studies import run_studies


def test_studies_report_progress_lines(tmp_path, caplog):
    ran = []
    studies = {name: (lambda out, name=name: ran.append(name)) for name in ("thiele", "order")}
    with caplog.at_level(logging.INFO, logger="granflow"):
        assert run_studies(studies, "all", tmp_path) == ["thiele", "order"]
    assert ran == ["thiele", "order"]
    text = "\n".join(r.getMessage() for r in caplog.records)
    assert "mass-transfer study all" in text
    assert "order (2 of 2)" in text and "2 studies into" in text
