"""report.html parses, is self-contained, and holds every summary key and every figure; the
loading figure marks the planted peaks and shades the impact phase."""

import base64
import io
import json
from html.parser import HTMLParser

import numpy as np
import pandas as pd
import pytest
from PIL import Image

from backhand.report.plots import loading_figure, plt
from backhand.report.run_folder import write_outputs
from backhand.studies.chapter6 import THESIS_TRIALS


class _Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.rows, self.images, self.links, self.ids, self.text = {}, {}, [], set(), []
        self._row, self._cells = None, None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "tr" and "data-key" in a:
            self._row, self._cells = a["data-key"], []
        elif tag == "td" and self._row is not None:
            self._cells.append("")
        elif tag == "img":
            self.images[a.get("data-figure")] = a["src"]
        elif tag in ("link", "script", "iframe") or (tag == "a" and "://" in a.get("href", "")):
            self.links.append((tag, a))

    def handle_endtag(self, tag):
        if tag == "tr" and self._row is not None:
            self.rows[self._row], self._row = self._cells, None

    def handle_data(self, data):
        self.text.append(data)
        if self._row is not None and self._cells:
            self._cells[-1] += data


@pytest.fixture(scope="module")
def written(short_run, tmp_path_factory):
    _, result = short_run
    folder = tmp_path_factory.mktemp("out")
    files = write_outputs(result, folder, {"options.grip_ramp_s": 0.01})
    page = _Page()
    page.feed((folder / "report.html").read_text(encoding="utf-8"))
    page.close()
    return result, files, page


def test_report_holds_every_summary_key_with_its_value(written):
    result, _, page = written
    assert set(page.rows) == set(result.summary)
    for key in ("mijf_n", "contact_time_ms", "mfet_first_15ms_nm"):
        assert float(page.rows[key][2]) == pytest.approx(result.summary[key], rel=1e-3)
    # trial 36's thesis values sit beside ours (Table 6.1, 6.4), imported, not re-typed
    assert float(page.rows["mfet_nm"][4]) == pytest.approx(THESIS_TRIALS[36]["loads"][0])
    assert float(page.rows["mijf_first_15ms_n"][4]) == pytest.approx(THESIS_TRIALS[36]["loads"][2])
    assert page.rows["peak_grip_thenar_n"][4] == ""  # the thesis gives no value there
    assert float(page.rows["ball_speed_out_m_s"][5]) == pytest.approx(THESIS_TRIALS[36]["speed"][0])


def test_report_embeds_every_figure_and_needs_nothing_outside(written):
    _, files, page = written
    figures = {k: v for k, v in files.items() if v.endswith(".png")}
    assert {"elbow_loading", "elbow_force", "grip_forces"} <= set(figures)
    assert set(page.images) == set(figures)
    for key, src in page.images.items():
        prefix = "data:image/png;base64,"
        assert src.startswith(prefix)
        embedded = Image.open(io.BytesIO(base64.b64decode(src[len(prefix):])))
        with Image.open(figures[key]) as on_disk:
            assert embedded.size == on_disk.size
    assert page.links == []  # no style sheet, script or page fetched from elsewhere
    assert "reconstructed" in page.ids and "RECONSTRUCTED motion." in "".join(page.text)
    assert "options.grip_ramp_s" in "".join(page.text)  # the --set override is shown


def test_outputs_record_the_overrides_for_redrawing(written):
    _, files, _ = written
    saved = json.loads(open(files["summary_json"]).read())
    assert saved["parameters"]["overrides"] == {"options.grip_ramp_s": 0.01}
    assert saved["parameters"]["racket_overrides"] == {}


def test_figures_carry_no_raw_column_names(short_run):
    from backhand.report.run_folder import _figures

    _, result = short_run
    for _, _, draw in _figures(result, "t").values():
        fig = draw()
        texts = [ax.get_xlabel() for ax in fig.axes] + [ax.get_ylabel() for ax in fig.axes]
        texts += [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]
        assert texts and not [t for t in texts if "_" in t]
        plt.close(fig)


def test_loading_figure_marks_the_planted_peaks_and_shades_the_impact_phase():
    t = np.arange(0.0, 0.0505, 0.0005)
    bump = lambda at, size: size * np.exp(-(((t - at) / 0.002) ** 2))  # noqa: E731
    series = pd.DataFrame({"time_s": t, "elbow_torque_flexion_nm": bump(0.008, -60.0) + bump(0.038, 90.0),
                           "elbow_torque_supination_nm": bump(0.004, -45.0), "elbow_force_n": 100 + bump(0.006, 90.0),
                           "forearm_wobbling_proximal_spring_n": bump(0.030, -20.0)})
    summary = {"mfet_nm": 90.0, "mfet_first_15ms_nm": -60.0, "mpst_nm": -45.0, "mpst_first_15ms_nm": -45.0,
               "mijf_n": 190.0, "mijf_first_15ms_n": 190.0, "mwmf_n": -20.0, "contact_time_ms": 4.0}
    fig = loading_figure(series, summary, "planted")
    try:
        where = {"mfet_nm": 38.0, "mfet_first_15ms_nm": 8.0, "mpst_nm": 4.0, "mijf_n": 6.0, "mwmf_n": 30.0}
        for key, at_ms in where.items():
            x, y = fig.loading_marks[key].get_data()
            assert x[0] == pytest.approx(at_ms) and y[0] == pytest.approx(summary[key])
        assert fig.loading_marks["mpst_first_15ms_nm"] is fig.loading_marks["mpst_nm"]  # one peak, one mark
        spans = [p for p in fig.axes[0].patches if p.get_label().startswith("impact phase")]
        start, width = spans[0].get_x(), spans[0].get_width()  # axvspan: a rectangle, x in data units
        assert start == pytest.approx(0.0) and start + width == pytest.approx(15.0)
    finally:
        plt.close(fig)


def test_a_failed_write_leaves_the_previous_outputs_whole(short_run, tmp_path, monkeypatch):
    import backhand.report.run_folder as outputs

    _, result = short_run
    (tmp_path / "report.html").write_text("earlier run")

    def broken(**_):
        raise RuntimeError("disk full")

    monkeypatch.setattr(outputs, "report_page", broken)
    with pytest.raises(RuntimeError):
        write_outputs(result, tmp_path)
    assert [p.name for p in tmp_path.iterdir()] == ["report.html"]  # nothing half-written, no staging folder
    assert (tmp_path / "report.html").read_text() == "earlier run"
