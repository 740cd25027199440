"""report.html reads top down: the headline (what was run, the four loading measures beside the
thesis's with the sign convention on each line) before the figures, the strength check and the
impact against the swing as tables, the long rest folded; notes under figures where the summary
raises one. Checked by parsing the page."""

import json
import math
from html.parser import HTMLParser

import pytest

from backhand.report.run_folder import write_outputs
from backhand.report.sections import figure_notes, strength_table
from backhand.simulation.conventions import in_sign_convention
from backhand.studies.chapter6 import THESIS_TRIALS


class _Outline(HTMLParser):
    """Section order, table rows by their data attribute, details blocks, figure notes."""

    def __init__(self):
        super().__init__()
        self.order, self.rows, self.row_classes, self.folded, self.notes = [], {}, {}, [], {}
        self.text, self._row, self._note, self._cells = [], None, None, None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag in ("section", "details") and "id" in a:
            self.order.append(a["id"])
            if tag == "details":
                self.folded.append(a["id"])
        marker = next((f"{k}:{v}" for k, v in a.items() if k in ("data-measure", "data-strength", "data-impact")),
                      None)
        if tag == "tr" and marker:
            self._row, self._cells = marker, []
            self.row_classes[marker] = a.get("class", "")
        elif tag == "td" and self._row is not None:
            self._cells.append("")
        elif tag == "p" and "data-note-for" in a:
            self._note = a["data-note-for"]
            self.notes.setdefault(self._note, []).append("")

    def handle_endtag(self, tag):
        if tag == "tr" and self._row is not None:
            self.rows[self._row], self._row = self._cells, None
        elif tag == "p":
            self._note = None

    def handle_data(self, data):
        self.text.append(data)
        if self._row is not None and self._cells:
            self._cells[-1] += data
        if self._note is not None:
            self.notes[self._note][-1] += data


def _outline(folder) -> _Outline:
    page = _Outline()
    page.feed((folder / "report.html").read_text(encoding="utf-8"))
    page.close()
    return page


@pytest.fixture(scope="module")
def chain_page(short_run, tmp_path_factory):
    _, result = short_run
    folder = tmp_path_factory.mktemp("chain")
    summary = in_sign_convention(result.summary, "chain")
    write_outputs(result, folder, summary=summary)
    return result, summary, folder, _outline(folder)


def test_sections_come_in_reading_order_and_the_long_ones_are_folded(chain_page):
    *_, page = chain_page
    expected = ["headline", "figures", "strength", "impact", "summary", "parameters", "options", "versions", "files",
                "cite"]
    assert [s for s in page.order if s in expected] == expected
    assert set(page.folded) == {"summary", "parameters", "options", "versions"}


def test_the_headline_holds_the_four_measures_beside_the_thesis_with_their_signs(chain_page):
    result, summary, _, page = chain_page
    thesis = dict(zip(("mfet_nm", "mpst_nm", "mijf_n", "mwmf_n"), THESIS_TRIALS[36]["loads"], strict=True))
    for key, value in thesis.items():
        cells = page.rows[f"data-measure:{key}"]
        assert float(cells[1]) == pytest.approx(summary[key], rel=1e-3)
        assert float(cells[4]) == pytest.approx(value)
    assert "supination positive" in page.rows["data-measure:mpst_nm"][6]
    assert "--signs thesis" in page.rows["data-measure:mpst_nm"][6]
    assert "flexion positive" in page.rows["data-measure:mfet_nm"][6]
    # when each peak came, from the series the run wrote
    at = float(page.rows["data-measure:mijf_n"][2])
    series = result.series
    assert series["elbow_force_n"].iloc[int(round(at / 0.5))] == pytest.approx(summary["mijf_n"], rel=1e-9)


def test_the_thesis_convention_changes_the_value_and_says_so(short_run, tmp_path):
    _, result = short_run
    summary = in_sign_convention(result.summary, "thesis")
    write_outputs(result, tmp_path, summary=summary)
    cells = _outline(tmp_path).rows["data-measure:mpst_nm"]
    assert float(cells[1]) == pytest.approx(-result.summary["mpst_nm"], rel=1e-3)
    assert cells[6].startswith("pronation positive")
    saved = json.loads((tmp_path / "trial-36-summary.json").read_text())
    assert saved["summary"]["mpst_nm"] == pytest.approx(-result.summary["mpst_nm"], rel=1e-12)


def test_the_strength_check_is_a_table_with_the_exceeded_rows_marked(chain_page):
    _, summary, folder, page = chain_page
    entries = summary["torque_limit_violations"]
    rows = {k: v for k, v in page.rows.items() if k.startswith("data-strength:")}
    assert len(rows) == len(entries)
    for entry in entries:
        key = f"data-strength:{entry['joint']} {entry['movement']}"
        assert ("over" in page.row_classes[key]) == bool(entry["exceeds"])
        if entry["peak_ratio"] is not None:
            assert float(rows[key][2]) == pytest.approx(entry["peak_ratio"], rel=2e-3)
            assert (entry["peak_ratio"] > 1) == bool(entry["exceeds"])
    html = (folder / "report.html").read_text(encoding="utf-8")
    assert "{'joint'" not in html and "{&#x27;joint" not in html  # no Python dict dumped on the page


def test_a_ratio_over_one_is_marked_and_sorted_first():
    entries = [{"joint": "wrist", "movement": "flexion", "peak_ratio": 0.5, "exceeds": False, "time_ms": 3.0,
                "torque_nm": 5.0, "max_torque_nm": 10.0, "angle_rad": 0.1, "velocity_rad_s": 1.0},
               {"joint": "elbow", "movement": "extension", "peak_ratio": 1.25, "exceeds": True, "time_ms": 8.0,
                "torque_nm": 50.0, "max_torque_nm": 40.0, "angle_rad": math.radians(30.0), "velocity_rad_s": 2.0}]
    html = strength_table(entries)
    assert html.index("elbow") < html.index("wrist")
    assert 'class="over" data-strength="elbow extension"' in html and "1 of 2" in html
    assert ">30<" in html  # the angle in degrees


def test_the_impact_table_adds_up(chain_page):
    _, summary, _, page = chain_page
    rows = {k.split(":", 1)[1]: v for k, v in page.rows.items() if k.startswith("data-impact:")}
    assert {"mijf_n", "mfet_nm", "mpst_nm", "magnitude_mfet_nm"} <= set(rows)
    for key, (_, with_ball, without, adds, _) in rows.items():
        if float(with_ball) * float(without) < 0:  # peaks of opposite sense: the size's row says it
            assert adds.startswith("opposite senses") and f"magnitude_{key}" in rows
            continue
        assert float(with_ball) - float(without) == pytest.approx(float(adds), abs=0.02 * max(1.0, abs(float(adds))))
        assert float(adds) == pytest.approx(summary[f"impact_increment_{key}"], rel=1e-3, abs=1e-3)
    assert any(not row[3].startswith("opposite") for row in rows.values())  # most rows are sums


def test_every_summary_key_is_still_on_the_page_once(chain_page):
    _, summary, folder, _ = chain_page
    html = (folder / "report.html").read_text(encoding="utf-8")
    for key in summary:
        assert html.count(f'data-key="{key}"') == 1


def test_notes_come_where_the_summary_raises_them():
    summary = {"mijf_n": 250.0, "no_ball_mijf_n": 240.0, "mfet_nm": 90.0, "mfet_first_15ms_nm": -60.0,
               "mpst_nm": 20.0, "mpst_first_15ms_nm": 20.0, "mwmf_n": -20.0, "contact_time_ms": None,
               "warnings": ["the ball was still on the strings at the end of the window: no contact time"]}
    notes = figure_notes(summary, {"mijf_n": 0.5, "mfet_nm": 38.0, "mpst_nm": 6.0, "mwmf_n": 20.0}, 2.0)
    early = [n for n in notes["elbow_force"] if n.startswith("MIJF peaks at 0.5 ms")]
    assert early and "2.0 ms" in early[0] and "240" in early[0]
    assert early[0] in notes["elbow_loading"]
    assert any(n.startswith("MFET's whole-window peak comes at 38.0 ms") for n in notes["elbow_torques"])
    assert not any("MPST" in n for n in notes.get("elbow_torques", []))  # a peak at 6 ms raises nothing
    assert any("undefined" in n and "still on the strings" in n for n in notes["ball_force"])


def test_a_note_is_printed_under_its_figure(short_run, tmp_path, monkeypatch):
    import backhand.report.run_folder as outputs

    _, result = short_run
    monkeypatch.setattr(outputs, "peak_times_ms", lambda series, summary: {"mijf_n": 0.5})
    write_outputs(result, tmp_path)
    page = _outline(tmp_path)
    assert any(n.startswith("MIJF peaks at 0.5 ms") for n in page.notes["elbow_force"])
    assert any(n.startswith("MIJF peaks at 0.5 ms") for n in page.notes["elbow_loading"])


def test_the_version_and_citation_are_recorded(chain_page):
    import backhand

    *_, folder, page = chain_page
    saved = json.loads((folder / "trial-36-summary.json").read_text())
    assert saved["software"] == {"name": "backhand", "version": backhand.__version__,
                                 "citation": backhand.__citation__}
    text = "".join(page.text)
    assert "Glynn" in text and f"backhand {backhand.__version__}" in text
